#pragma once
/// Demonstration files read in the core, so a C++ integrator loads the bundled set (and its own
/// recordings) as the Python package does (gco.demos builds on these).
///
/// CSV: an optional `# frame: <link>` line (the link whose poses these are; none: `tcp`), then
/// the header `t,x,y,z,qx,qy,qz,qw` (extra columns ignored, missing or repeated ones refused),
/// one row per sample with as many fields as the header: time (s), position (m), unit
/// quaternion (x, y, z, w) in the world frame. UTF-8 (a leading byte-order mark allowed), LF,
/// CRLF or CR line ends, blank lines skipped, CSV quoting as Python's csv module reads it. A
/// number is a decimal literal: an optional sign, digits with an optional fraction, an optional
/// exponent, spaces or tabs around it; nothing else (no empty field, no 1_0, hex, inf or nan).
///
/// A bundle directory: its `cell_<row>_<col>_<name>.csv` files, sorted by name, the cell from
/// the name. (Its demos.npz is the Python package's cache of the same CSVs.)

#include "gco/types.hpp"

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace gco {

/// Every problem with a demonstration file: one line naming the file and the row.
class DemonstrationFileError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Bounds, checked before anything is allocated.
struct DemonstrationLimits {
  static constexpr std::size_t kMaxCsvBytes = std::size_t{64} << 20;  ///< one CSV file
  static constexpr std::size_t kMaxLineBytes = 131072;                ///< one CSV line
  static constexpr std::size_t kMaxSamples = 4000000;  ///< samples in one file or bundle
  static constexpr std::size_t kMaxDemos = 10000;      ///< demonstrations in one bundle
  static constexpr int kMaxCell = 1000000;             ///< 0 <= row, col < kMaxCell
  static constexpr std::size_t kMaxName = 128;         ///< characters of a name
  static constexpr double kMaxCoordinate = 1e12;       ///< m, |position|
  static constexpr double kMaxTime = 1e15;             ///< s, |time|
  static constexpr double kQuaternionTolerance = 1e-3; ///< | |q| - 1 | at most
};

/// One demonstration as its file states it: poses of link `frame` (convert them to the tcp
/// with fixed_transform_from_urdf_file when it is another link).
struct DemonstrationRecord {
  std::string name;                  ///< the file's name without .csv
  std::array<int, 2> cell{{-1, -1}};  ///< (row, col) from a bundle name; -1 when none
  std::string frame = "tcp";         ///< the link of the `# frame:` line (tcp without one)
  Demonstration demonstration;       ///< its samples, poses of `frame`
};

/// The demonstration in the bytes of a CSV file; messages name `where` (the file) and the row.
DemonstrationRecord parse_demonstration_csv(const std::string& bytes, const std::string& where);

/// Reads one CSV file (at most kMaxCsvBytes).
DemonstrationRecord load_demonstration_csv(const std::string& path);

/// The checks every demonstration's rows pass, naming `where` and the row: at least 2 samples,
/// finite values within kMaxTime / kMaxCoordinate, unit quaternions (within
/// kQuaternionTolerance), increasing time. `lines[i]`: the file row of sample i (empty: row
/// first_row + i).
void check_demonstration_rows(const std::string& where, const Eigen::VectorXd& time,
                              const Positions& positions, const Quaternions& orientations,
                              long long first_row = 2, const std::vector<long long>& lines = {});

/// The `cell_<row>_<col>_<name>.csv` files of a bundle directory, sorted by name (an empty
/// list when there are none); a CSV named otherwise, or with a cell out of range, is refused.
std::vector<std::string> bundle_csv_files(const std::string& directory);

/// The cell in a bundle CSV's file name; DemonstrationFileError naming the file otherwise.
std::array<int, 2> bundle_csv_cell(const std::string& path);

/// The demonstrations of a bundle directory (its CSVs) or of one CSV file.
std::vector<DemonstrationRecord> load_demonstrations(const std::string& path);

}  // namespace gco
