# The layering check (scripts/check_layers.py) and its own test; included from
# tests/CMakeLists.txt. Neither builds anything: both read the source tree.
find_package(Python3 COMPONENTS Interpreter REQUIRED)

# The real tree: fails when a source file includes across a forbidden layer.
add_test(NAME layers_check
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
                 --root ${PROJECT_SOURCE_DIR})

# The check itself, on fake trees: clean passes, each planted violation fails.
add_test(NAME layers_check_catches_violation
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/layers_test.py
                 --script ${PROJECT_SOURCE_DIR}/scripts/check_layers.py)

set_tests_properties(layers_check layers_check_catches_violation PROPERTIES
                     LABELS layers TIMEOUT 60)
