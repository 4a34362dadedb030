#pragma once
// KITTI's HDL-64E scans report every point slightly too low: the elevation of each beam is off by about
// 0.2 deg (Deschaud, IMLS-SLAM, ICRA 2018; KISS-ICP corrects it by default, 0.205 deg). Uncorrected, the
// ground seen far ahead and far behind bends down by range x 0.0036, and a scan-to-map fit turns that into a
// steady pitch drift (measured on simulated sequences, whose sensor has the same bias: -0.002 to -0.007 deg
// a frame about the lateral axis, most of A-LOAM's t_rel). The simulator reproduces the bias
// (sensor.elevation_bias_deg), so the same correction fits both.
#include "common/point_cloud.hpp"

namespace sp {

// KITTI's artefact as IMLS-SLAM and KISS-ICP correct it: the default of every reader of KITTI scans (sp_odom's
// pipeline.elevation_correction_deg, sp_match's --elevation-correction, the registration benchmarks'
// bench.methods.elevation_correction_deg, the pseudo ground truth's elevation_correction_deg). 0 for a sensor
// without it.
inline constexpr double kKittiElevationCorrectionDeg = 0.205;
// The largest correction any of them accepts (either sign): beyond it no sensor is mis-calibrated but mis-read.
inline constexpr double kMaxElevationCorrectionDeg = 2.0;

// Rotates every point by `degrees` about the horizontal axis normalize(p x z), raising it (the correction of
// IMLS-SLAM and KISS-ICP); points on the z axis are left as they are. 0: the cloud unchanged.
void correct_elevation(PointCloud& cloud, double degrees);

}  // namespace sp
