// The HDL-32E laser table: the built-in one, the db.xml and ROS YAML files of the
// shared data (which must agree with it), and broken files.

#include "velodyne/calibration.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "packet_builder.hpp"

namespace navgraph::velodyne {
namespace {

using ::testing::HasSubstr;
using testing::kCalibrationXml;
using testing::kCalibrationYaml;
using testing::TempPath;

std::string WriteText(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path) << text;
  return path;
}

void ExpectSameTable(const Calibration& a, const Calibration& b, double tol_deg) {
  for (int i = 0; i < kHdl32eLasers; ++i) {
    EXPECT_NEAR(a.lasers[i].vertical_deg, b.lasers[i].vertical_deg, tol_deg) << "laser " << i;
    EXPECT_NEAR(a.lasers[i].rotational_deg, b.lasers[i].rotational_deg, tol_deg) << "laser " << i;
    EXPECT_NEAR(a.lasers[i].distance_m, b.lasers[i].distance_m, 1e-9) << "laser " << i;
    EXPECT_NEAR(a.lasers[i].vertical_offset_m, b.lasers[i].vertical_offset_m, 1e-9);
    EXPECT_NEAR(a.lasers[i].horizontal_offset_m, b.lasers[i].horizontal_offset_m, 1e-9);
    EXPECT_EQ(a.ring[i], b.ring[i]) << "laser " << i;
  }
}

TEST(Calibration, BuiltInTableIsTheManualsFan) {
  const Calibration c = Hdl32eCalibration();
  EXPECT_DOUBLE_EQ(c.lasers[0].vertical_deg, -30.67);
  EXPECT_DOUBLE_EQ(c.lasers[1].vertical_deg, -9.33);
  EXPECT_DOUBLE_EQ(c.lasers[2].vertical_deg, -29.33);
  EXPECT_DOUBLE_EQ(c.lasers[31].vertical_deg, 10.67);
  // Rings are a permutation sorted by elevation: ring 0 is laser 0 (lowest), ring 31
  // laser 31 (highest), and elevations rise 4/3° per ring.
  std::set<uint16_t> rings(c.ring.begin(), c.ring.end());
  EXPECT_EQ(rings.size(), 32u);
  EXPECT_EQ(c.ring[0], 0);
  EXPECT_EQ(c.ring[31], 31);
  EXPECT_EQ(c.ring[1], 16);  // -9.33° is the 17th lowest
  std::array<double, 32> by_ring{};
  for (int i = 0; i < 32; ++i) by_ring[c.ring[i]] = c.lasers[i].vertical_deg;
  for (int r = 1; r < 32; ++r) EXPECT_NEAR(by_ring[r] - by_ring[r - 1], 4.0 / 3.0, 0.011);
}

TEST(Calibration, XmlFileMatchesTheBuiltInTable) {
  const Calibration xml = LoadCalibrationXml(kCalibrationXml);
  EXPECT_EQ(xml.source, kCalibrationXml);
  ExpectSameTable(xml, Hdl32eCalibration(), 1e-6);  // the file stores -9.3299999
}

TEST(Calibration, YamlFileMatchesTheBuiltInTable) {
  // The YAML holds the radians of the xml's float values (-9.3299999°).
  ExpectSameTable(LoadCalibrationYaml(kCalibrationYaml), Hdl32eCalibration(), 1e-6);
  ExpectSameTable(LoadCalibration(kCalibrationYaml), LoadCalibration(kCalibrationXml), 1e-6);
}

TEST(Calibration, EmptyPathIsTheBuiltInTable) {
  ExpectSameTable(LoadCalibration(""), Hdl32eCalibration(), 0);
}

std::string YamlLaser(int id, double vert_rad, const std::string& extra = "") {
  return "- {laser_id: " + std::to_string(id) + ", vert_correction: " + std::to_string(vert_rad) +
         extra + "}\n";
}

std::string YamlTable(int skip = -1, int dup = -1) {
  std::string s = "lasers:\n";
  for (int i = 0; i < 32; ++i) {
    if (i != skip) s += YamlLaser(i, -0.5 + i * 0.02);
  }
  if (dup >= 0) s += YamlLaser(dup, 0.1);
  return s + "num_lasers: 32\n";
}

TEST(Calibration, YamlCorrectionsAreConvertedToDegreesAndMetres) {
  std::string s = "lasers:\n";
  for (int i = 0; i < 32; ++i) {
    s += YamlLaser(i, 0.1,
                   i == 3 ? ", rot_correction: -0.05, dist_correction: 0.012, "
                            "vert_offset_correction: 0.2, horiz_offset_correction: 0.03"
                          : "");
  }
  const Calibration c = LoadCalibrationYaml(WriteText("corr.yaml", s));
  EXPECT_NEAR(c.lasers[3].vertical_deg, 0.1 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(c.lasers[3].rotational_deg, -0.05 * 180 / M_PI, 1e-9);
  EXPECT_DOUBLE_EQ(c.lasers[3].distance_m, 0.012);
  EXPECT_DOUBLE_EQ(c.lasers[3].vertical_offset_m, 0.2);
  EXPECT_DOUBLE_EQ(c.lasers[3].horizontal_offset_m, 0.03);
}

struct BadFile {
  const char* name;
  std::string text;
  std::string error;  // after "PATH"
};

class BadYaml : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadYaml, ErrorNamesFileAndLine) {
  const std::string path = WriteText(GetParam().name, GetParam().text);
  try {
    LoadCalibrationYaml(path);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + GetParam().error));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Files, BadYaml,
    ::testing::Values(
        BadFile{"syntax.yaml", "lasers: [\n  {laser_id: 0,\n", ":3: YAML error"},
        BadFile{"nolasers.yaml", "num_lasers: 32\n", ":1: no 'lasers' list"},
        BadFile{"missing.yaml", YamlTable(7), ": the HDL-32E needs lasers 0..31; missing: 7"},
        BadFile{"dup.yaml", YamlTable(-1, 5), ":34: laser 5: given twice (first at line 7)"},
        BadFile{"count.yaml", "lasers: []\nnum_lasers: 64\n", ":2: num_lasers = 64"},
        BadFile{"noid.yaml", "lasers:\n- {vert_correction: 0.1}\n",
                ":2: laser entry has no 'laser_id'"},
        BadFile{"text.yaml", "lasers:\n- {laser_id: 0,\n   vert_correction: abc}\n",
                ":3: 'vert_correction' is not a number"},
        BadFile{"range.yaml", "lasers:\n" + YamlLaser(0, 2.0),
                ":2: laser 0: vertical angle 114.591559 deg outside [-90, 90]"},
        BadFile{"id.yaml", "lasers:\n" + YamlLaser(40, 0.0), ":2: laser 40: id outside 0..31"}));

TEST(Calibration, MissingFileIsNamed) {
  EXPECT_THROW(
      {
        try {
          LoadCalibration("/nonexistent/db.xml");
        } catch (const std::runtime_error& e) {
          EXPECT_THAT(e.what(), HasSubstr("/nonexistent/db.xml: cannot open"));
          throw;
        }
      },
      std::runtime_error);
  EXPECT_THROW(LoadCalibration("/nonexistent/db.yaml"), std::runtime_error);
  EXPECT_THROW(LoadCalibration("table.csv"), std::runtime_error);
}

std::string XmlTable(const std::string& laser3) {
  std::string s = "<?xml version=\"1.0\"?>\n<boost_serialization>\n<DB>\n<points_>\n";
  for (int i = 0; i < 32; ++i) {
    s += "<item><px><id_>" + std::to_string(i) + "</id_>";
    s += i == 3 ? laser3 : "<vertCorrection_>" + std::to_string(-30 + i) + "</vertCorrection_>";
    s += "</px></item>\n";
  }
  return s + "</points_>\n</DB>\n</boost_serialization>\n";
}

class BadXml : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadXml, ErrorNamesFileAndLine) {
  const std::string path = WriteText(GetParam().name, GetParam().text);
  try {
    LoadCalibrationXml(path);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + GetParam().error));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Files, BadXml,
    ::testing::Values(
        BadFile{"broken.xml", "<a>\n<b>\n</a>\n", ":2: XML error: XML_ERROR_MISMATCHED_ELEMENT"},
        BadFile{"nodb.xml", "<?xml version=\"1.0\"?>\n<other/>\n", ":2: not a Velodyne db.xml"},
        BadFile{"novert.xml", XmlTable(""), ":8: <px> has no <vertCorrection_>"},
        BadFile{"text.xml", XmlTable("<vertCorrection_>x</vertCorrection_>"),
                ":8: <vertCorrection_> is not a number: 'x'"},
        BadFile{"range.xml", XmlTable("<vertCorrection_>95</vertCorrection_>"),
                ":8: laser 3: vertical angle 95.000000 deg outside [-90, 90]"}));

TEST(Calibration, XmlCorrectionsAreInCentimetres) {
  const Calibration c = LoadCalibrationXml(WriteText(
      "cm.xml", XmlTable("<vertCorrection_>-27</vertCorrection_><distCorrection_>2.5</"
                         "distCorrection_><vertOffsetCorrection_>20</vertOffsetCorrection_>")));
  EXPECT_DOUBLE_EQ(c.lasers[3].distance_m, 0.025);
  EXPECT_DOUBLE_EQ(c.lasers[3].vertical_offset_m, 0.2);
  EXPECT_EQ(c.ring[3], 3);
}

}  // namespace
}  // namespace navgraph::velodyne
