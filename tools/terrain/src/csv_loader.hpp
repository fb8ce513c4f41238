#pragma once
// CSV terrain datasets (layout of data/vulpi): DIR/CLASS/ holds the runs of one class, each run a
// pair imu_<ID>.csv + pro_<ID>.csv. Contract:
//  - Runs are found by pattern: any <ID> (imu_1/pro_1, imu_00/pro_00, imu_a3/pro_a3); numeric IDs
//    also pair across zero padding (imu_1 with pro_01). A file without its partner is skipped with
//    a warning naming it (Dataset::warnings and the progress callback).
//  - Columns are read by name (header row; aliases below), in any order. A time column (time, t,
//    timestamp, time_s; seconds) is required per file. Rows with a non-numeric/empty cell or a
//    timestamp not after the previous row are skipped and counted (warning per file).
//  - Each file's rate is 1 / median sample interval (reported in Dataset::input_rate_hz). Every
//    input is resampled onto the window clock (rate_hz; <= 0: the highest input rate, rounded to
//    1 Hz): linear interpolation, or the mean over the clock period when the input is more than
//    1.5x faster than the clock (anti-aliasing box filter).
//  - A timestamp gap (interval > 2.5 x the file's median interval and > 1.5 clock periods) makes
//  the
//    clock samples inside it invalid; a window containing one is dropped as "timestamp_gap".
//    Windows are otherwise dropped only for the pipeline's reasons (pipeline.hpp), each counted.
#include <string>

#include "terrain_dataset.hpp"

namespace polibot::terrain {

Dataset dataset_from_csv_dir(const std::string& dir, const proprio::ProprioConfig& config,
                             double rate_hz, const Progress& progress);

}  // namespace polibot::terrain
