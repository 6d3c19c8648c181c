# One helper for every navgraph library: alias navgraph::<name>, C++20, warnings,
# sanitizers, install/export, navgraph::base (the shared helpers). Sources are listed
# explicitly by the caller.
function(navgraph_set_target_properties target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
    if(NAVGRAPH_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
  if(NAVGRAPH_SANITIZE)
    target_compile_options(${target} PUBLIC -fsanitize=${NAVGRAPH_SANITIZE} -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=${NAVGRAPH_SANITIZE})
  endif()
endfunction()

# navgraph_add_library(NAME <name> SOURCES ... [PUBLIC_LINK ...] [PRIVATE_LINK ...])
function(navgraph_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC_LINK;PRIVATE_LINK;INCLUDE_DIRS" ${ARGN})
  set(target navgraph_${ARG_NAME})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(navgraph::${ARG_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME})
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_LINK} PRIVATE ${ARG_PRIVATE_LINK})
  if(NOT ARG_NAME STREQUAL "base")
    target_link_libraries(${target} PUBLIC navgraph::base)  # the shared helpers
  endif()
  foreach(dir IN LISTS ARG_INCLUDE_DIRS)
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${dir}>)
  endforeach()
  target_include_directories(${target} PUBLIC $<INSTALL_INTERFACE:include> $<INSTALL_INTERFACE:include/navgraph>)
  navgraph_set_target_properties(${target})
  install(TARGETS ${target} EXPORT navgraphTargets ARCHIVE DESTINATION lib)
endfunction()

# ---- domains, their algorithms, adapters and tests (docs/architecture.md) ---------------
#
# navgraph_add_domain(<domain> REGISTER <register.cpp> [LINK ...] [INCLUDE_DIRS ...])
#   The node library navgraph::<domain>_nodes: the domain's register.cpp (the one list of
#   its node types) and every adapter that navgraph_add_algorithm adds to it.
function(navgraph_add_domain domain)
  cmake_parse_arguments(ARG "" "REGISTER" "LINK;INCLUDE_DIRS" ${ARGN})
  navgraph_add_library(NAME ${domain}_nodes
    SOURCES ${ARG_REGISTER}
    PUBLIC_LINK navgraph::engine ${ARG_LINK}
    INCLUDE_DIRS ${ARG_INCLUDE_DIRS})
endfunction()

# navgraph_add_algorithm(NAME <name> SOURCES ... [PUBLIC_LINK ...] [PRIVATE_LINK ...]
#                        [INCLUDE_DIRS ...] [DOMAIN <domain> ADAPTERS <kind>_node.cpp ...
#                        [ADAPTER_LINK ...]]
#                        [TESTS <dir>/<file>_test.cpp ...] [TEST_LIBS ...])
#   One call per algorithm: its library navgraph::<name> (no engine; navgraph_add_library),
#   its node adapters, compiled into navgraph::<domain>_nodes (with ADAPTER_LINK, what the
#   adapters need beyond the library), and its tests (paths under
#   tests/), each linked with the library and TEST_LIBS. A test tests/<dir>/<file>.cpp
#   is named <dir>_<file> (<file> alone when it already starts with <dir>_ or sits at the
#   top of tests/).
function(navgraph_add_algorithm)
  cmake_parse_arguments(ARG "" "NAME;DOMAIN"
    "SOURCES;PUBLIC_LINK;PRIVATE_LINK;INCLUDE_DIRS;ADAPTERS;ADAPTER_LINK;TESTS;TEST_LIBS" ${ARGN})
  navgraph_add_library(NAME ${ARG_NAME} SOURCES ${ARG_SOURCES}
    PUBLIC_LINK ${ARG_PUBLIC_LINK} PRIVATE_LINK ${ARG_PRIVATE_LINK}
    INCLUDE_DIRS ${ARG_INCLUDE_DIRS})
  if(ARG_ADAPTERS)
    if(NOT ARG_DOMAIN)
      message(FATAL_ERROR "navgraph_add_algorithm(${ARG_NAME}): ADAPTERS need a DOMAIN")
    endif()
    target_sources(navgraph_${ARG_DOMAIN}_nodes PRIVATE ${ARG_ADAPTERS})
    target_link_libraries(navgraph_${ARG_DOMAIN}_nodes PRIVATE navgraph::${ARG_NAME}
      ${ARG_ADAPTER_LINK})
  endif()
  foreach(test IN LISTS ARG_TESTS)
    navgraph_declare_test(${test} LIBS navgraph::${ARG_NAME} ${ARG_TEST_LIBS})
  endforeach()
endfunction()

# navgraph_declare_test(<dir>/<file>.cpp LIBS ...): a test under tests/, built by
# tests/CMakeLists.txt (navgraph_add_declared_tests) when the tests are on.
function(navgraph_declare_test source)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  get_filename_component(stem ${source} NAME_WE)
  get_filename_component(dir ${source} DIRECTORY)
  set(name ${stem})
  if(dir AND NOT stem MATCHES "^${dir}_")
    set(name ${dir}_${stem})
  endif()
  set_property(GLOBAL APPEND PROPERTY NAVGRAPH_DECLARED_TESTS ${name})
  set_property(GLOBAL PROPERTY NAVGRAPH_TEST_${name}_SOURCE ${PROJECT_SOURCE_DIR}/tests/${source})
  set_property(GLOBAL PROPERTY NAVGRAPH_TEST_${name}_LIBS ${ARG_LIBS})
endfunction()
