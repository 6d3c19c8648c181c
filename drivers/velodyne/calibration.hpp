#pragma once

// The HDL-32E laser table: per laser its elevation and the small corrections of a
// factory calibration. The built-in table is the nominal one of the HDL-32E User's
// Manual (elevations -30.67° ... +10.67° in 1.33° steps, fired in interleaved order:
// laser 0 = -30.67°, laser 1 = -9.33°, laser 2 = -29.33°, ...). Files in the two
// formats users have are read too: Velodyne's db.xml (VeloView, the ROS driver's
// gen_calibration input) and the ROS velodyne_pointcloud YAML.

#include <array>
#include <cstdint>
#include <string>

namespace navgraph::velodyne {

inline constexpr int kHdl32eLasers = 32;

// One laser's geometry. Lengths in metres, angles in degrees, whatever the file used.
struct LaserCorrection {
  double vertical_deg = 0.0;         // elevation above the horizontal plane [deg], up > 0
  double rotational_deg = 0.0;       // azimuth correction, subtracted from the encoder [deg]
  double distance_m = 0.0;           // added to every measured range [m]
  double vertical_offset_m = 0.0;    // beam origin above the sensor's origin [m]
  double horizontal_offset_m = 0.0;  // beam origin sideways of the rotation axis [m]
};

struct Calibration {
  std::array<LaserCorrection, kHdl32eLasers> lasers{};
  // ring[laser]: rank of the laser's elevation, 0 = lowest. Filled by ComputeRings().
  std::array<uint16_t, kHdl32eLasers> ring{};
  std::string source = "built-in HDL-32E table";  // the file it came from, for messages

  // Sorts the lasers by elevation into ring (ties broken by laser index).
  void ComputeRings();
};

// The nominal HDL-32E table (no corrections), rings computed.
Calibration Hdl32eCalibration();

// Velodyne db.xml (boost serialization: DB/points_/item/px with id_, vertCorrection_
// [deg], rotCorrection_ [deg], distCorrection_ [cm], vertOffsetCorrection_ [cm],
// horizOffsetCorrection_ [cm]). The HDL-64E-sized files list 64 entries; the ones with
// id_ >= 32 are ignored. Throws std::runtime_error "FILE:LINE: ..." on a parse error, a
// missing or duplicate laser, or an out-of-range value.
Calibration LoadCalibrationXml(const std::string& path);

// ROS velodyne_pointcloud YAML (lasers: [{laser_id, vert_correction [rad],
// rot_correction [rad], dist_correction [m], vert_offset_correction [m],
// horiz_offset_correction [m]}], num_lasers). Throws std::runtime_error
// "FILE:LINE: ..." naming the key.
Calibration LoadCalibrationYaml(const std::string& path);

// By extension: ".xml" or ".yaml"/".yml"; "" = the built-in table.
Calibration LoadCalibration(const std::string& path);

}  // namespace navgraph::velodyne
