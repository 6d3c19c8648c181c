#!/usr/bin/env python3
"""Tests of scripts/check_layers.py on a tiny fake tree.

Each test writes a clean tree into a temporary directory, plants one include in one file
and runs the check on it. Run: python3 tests/layers_test.py [--script PATH] [unittest args]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent.parent / "scripts" / "check_layers.py"

# A clean tree: path -> text. Every file includes only what its layer may.
CLEAN_TREE = {
    "engine/msgs/include/navgraph/msgs/messages.hpp": "#pragma once\n#include <vector>\n",
    "engine/include/navgraph/engine/node.hpp":
        '#pragma once\n#include "navgraph/msgs/messages.hpp"\n',
    "engine/src/runtime.cpp":
        '#include "navgraph/engine/node.hpp"\n#include "tbb/flow_graph.h"\n',
    "nodes/perception/ground_removal.hpp":
        '#pragma once\n#include "navgraph/msgs/messages.hpp"\n#include <Eigen/Core>\n',
    "nodes/perception/ground_removal.cpp": '#include "perception/ground_removal.hpp"\n',
    "nodes/perception/x_node.cpp":
        '#include "navgraph/engine/node.hpp"\n#include "perception/ground_removal.hpp"\n',
    "nodes/mapping/tools/eval_tool.cpp": '#include "perception/ground_removal.hpp"\n',
    "nodes/digital_map/osm_file.hpp": '#pragma once\n#include "navgraph/msgs/messages.hpp"\n',
    "nodes/digital_map/osm_file.cpp": '#include "digital_map/osm_file.hpp"\n',
    "drivers/velodyne/hdl32e.hpp": '#pragma once\n#include "navgraph/msgs/messages.hpp"\n',
    "drivers/velodyne/hdl32e.cpp": '#include "hdl32e.hpp"\n',
    "drivers/velodyne/velodyne_nodes.cpp":
        '#include "navgraph/engine/node.hpp"\n#include "velodyne/hdl32e.hpp"\n',
}

ENGINE_FILE = "engine/src/runtime.cpp"
ALGORITHM = "nodes/perception/ground_removal.cpp"
ADAPTER = "nodes/perception/x_node.cpp"
TOOL = "nodes/mapping/tools/eval_tool.cpp"
DRIVER = "drivers/velodyne/hdl32e.cpp"
DRIVER_ADAPTER = "drivers/velodyne/velodyne_nodes.cpp"
DIGITAL_MAP = "nodes/digital_map/osm_file.cpp"

ENGINE_HEADER = "navgraph/engine/node.hpp"
ALGORITHM_HEADER = "perception/ground_removal.hpp"
DRIVER_HEADER = "velodyne/hdl32e.hpp"
DIGITAL_MAP_HEADER = "digital_map/osm_file.hpp"


class LayersTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.root = Path(self._tmp.name)
        for path, text in CLEAN_TREE.items():
            self.write(path, text)

    def tearDown(self):
        self._tmp.cleanup()

    def write(self, path: str, text: str) -> None:
        (self.root / path).parent.mkdir(parents=True, exist_ok=True)
        (self.root / path).write_text(text)

    def plant(self, path: str, text: str) -> int:
        """Appends text to a file; returns the line number of its first line."""
        existing = (self.root / path).read_text() if (self.root / path).exists() else ""
        self.write(path, existing + text)
        return existing.count("\n") + 1

    def check(self) -> tuple[int, str]:
        result = subprocess.run([sys.executable, str(SCRIPT), "--root", str(self.root)],
                                capture_output=True, text=True)
        return result.returncode, result.stdout + result.stderr

    def assert_clean(self) -> None:
        code, output = self.check()
        self.assertEqual(code, 0, output)

    def assert_rejected(self, path: str, include: str) -> str:
        """Plants the include, checks that it is reported at its line; returns the output."""
        line = self.plant(path, f'#include "{include}"\n')
        return self.assert_reported(path, line, include)

    def assert_reported(self, path: str, line: int, include: str) -> str:
        code, output = self.check()
        self.assertEqual(code, 1, output)
        self.assertIn(f'{path}:{line}: ', output)
        self.assertIn(f'"{include}"', output)
        return output

    def assert_accepted(self, path: str, *includes: str) -> None:
        for include in includes:
            self.plant(path, f'#include "{include}"\n')
        self.assert_clean()

    def test_clean_tree_passes(self):
        self.assert_clean()

    # The violations.

    def test_engine_may_not_include_a_node_header(self):
        self.assert_rejected(ENGINE_FILE, ALGORITHM_HEADER)

    def test_algorithm_may_not_include_the_engine(self):
        self.assert_rejected(ALGORITHM, ENGINE_HEADER)

    def test_algorithm_may_not_include_a_driver(self):
        self.assert_rejected(ALGORITHM, DRIVER_HEADER)

    def test_driver_may_not_include_a_node_header(self):
        self.assert_rejected(DRIVER, ALGORITHM_HEADER)

    def test_driver_adapter_may_not_include_an_algorithm(self):
        self.assert_rejected(DRIVER_ADAPTER, ALGORITHM_HEADER)

    def test_engine_may_not_include_a_driver(self):
        self.assert_rejected(ENGINE_FILE, DRIVER_HEADER)

    def test_violation_names_both_layers_and_the_resolved_file(self):
        output = self.assert_rejected(ALGORITHM, ENGINE_HEADER)
        self.assertIn('node_algorithm may not include "navgraph/engine/node.hpp" '
                      "(engine/include/navgraph/engine/node.hpp, layer engine)", output)

    def test_digital_map_may_not_include_an_algorithm_or_a_driver(self):
        self.assert_rejected(DIGITAL_MAP, ALGORITHM_HEADER)
        self.assert_rejected(DIGITAL_MAP, DRIVER_HEADER)

    # What is allowed.

    def test_algorithms_and_drivers_may_include_the_digital_map(self):
        self.assert_accepted(ALGORITHM, DIGITAL_MAP_HEADER)
        self.assert_accepted(DRIVER, DIGITAL_MAP_HEADER)

    def test_tool_may_include_the_engine_and_drivers(self):
        self.assert_accepted(TOOL, ENGINE_HEADER, DRIVER_HEADER)

    def test_adapter_may_include_the_engine(self):
        self.assert_accepted(ADAPTER, ENGINE_HEADER)

    def test_third_party_and_angle_includes_are_ignored(self):
        self.plant(ALGORITHM, f"#include <{ENGINE_HEADER}>\n")
        self.assert_accepted(ALGORITHM, "tbb/flow_graph.h", "Eigen/Core")

    # Comments.

    def test_commented_out_include_is_ignored(self):
        self.plant(ALGORITHM, f'// #include "{ENGINE_HEADER}"\n')
        self.plant(ALGORITHM, f'/* old:\n#include "{ENGINE_HEADER}"\n*/\n')
        self.plant(ALGORITHM, f'/* one line */ // #include "{DRIVER_HEADER}"\n')
        self.assert_clean()

    def test_include_after_a_block_comment_counts(self):
        self.plant(ALGORITHM, "/* a block\n   comment */\n")
        self.assert_rejected(ALGORITHM, ENGINE_HEADER)

    def assert_opener_starts_no_comment(self, code_line: str) -> None:
        """Read wrongly, the '/*' of code_line would open a comment closed after the include."""
        self.plant(ALGORITHM, code_line)
        line = self.plant(ALGORITHM, f'#include "{ENGINE_HEADER}"\n')
        self.plant(ALGORITHM, 'const char* kEnd = "*/";\n')
        self.assert_reported(ALGORITHM, line, ENGINE_HEADER)

    def test_comment_opener_inside_a_string_starts_no_comment(self):
        self.assert_opener_starts_no_comment('const char* kGlob = "*.cpp/*";\n')

    def test_comment_opener_inside_a_raw_string_starts_no_comment(self):
        self.assert_opener_starts_no_comment('const char* kRaw = R"(")/*)";\n')

    # Resolution.

    def test_first_include_root_wins(self):
        # nodes/ comes before drivers/: "velodyne/hdl32e.hpp" now names a node header.
        self.write("nodes/velodyne/hdl32e.hpp", "#pragma once\n")
        output = self.assert_rejected(DRIVER_ADAPTER, DRIVER_HEADER)
        self.assertIn("(nodes/velodyne/hdl32e.hpp, layer node_algorithm)", output)

    def test_own_directory_comes_first(self):
        self.write("nodes/perception/velodyne/hdl32e.hpp", "#pragma once\n")
        self.assert_accepted(ALGORITHM, DRIVER_HEADER)

    def test_file_without_a_layer_is_reported(self):
        self.write("engine/stray.cpp", '#include "navgraph/engine/node.hpp"\n')
        code, output = self.check()
        self.assertEqual(code, 1, output)
        self.assertIn("engine/stray.cpp:1: no layer rule matches", output)


def main() -> None:
    global SCRIPT
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--script", type=Path, default=SCRIPT)
    args, unittest_args = parser.parse_known_args()
    SCRIPT = args.script.resolve()
    unittest.main(argv=[sys.argv[0], *unittest_args])


if __name__ == "__main__":
    main()
