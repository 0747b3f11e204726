#pragma once
/// A worksite description (a scene TOML file, assets/scenes/*.toml) read and validated in the
/// core, so a C++ integrator loads the same files the Python package does (gco.worksite builds
/// its Worksite from this). Values are as the file states them: metres, degrees for angles,
/// every optional key an std::optional (the defaults live with their users: gco.cycle's Feed and
/// Tool, the Worksite's tile mass). The TOML parser (toml++) stays in the implementation.
///
/// Beyond one file:
/// - `extends = "other.toml"` (top level): this file is the other one with the tables and keys
///   it states replaced (tables merge key by key, any other value, [[obstacles]] included, is
///   replaced whole). Paths in each file are relative to that file; a cycle is refused.
/// - `gco:<name>` (robot.urdf, extends): a file of the package's assets, looked up as
///   `<assets>/urdf/<name>`, `<assets>/scenes/<name>`, then `<assets>/<name>`. So a scene
///   copied anywhere keeps its robot and its base scene.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace gco {

/// Every problem with a scene file: one line, "<file>:<line>: <key>: <what>" (the line when it
/// is known), the nearest valid key for an unknown one. A std::invalid_argument, so Python gets
/// a ValueError.
class WorksiteError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Bounds of what a scene file may say, checked before anything is built from it.
struct WorksiteLimits {
  static constexpr std::size_t kMaxBytes = 1 << 20;     ///< a scene file, read no further
  static constexpr int kMaxGridSide = 200;              ///< rows, cols (at least 5)
  static constexpr int kMaxGridCells = 2500;            ///< rows x cols
  static constexpr double kMaxLength = 1000.0;          ///< m, |coordinate| and size
  static constexpr double kMinLength = 1e-6;            ///< m, the smallest size
  static constexpr double kMaxAngle = 360.0;            ///< degrees
  static constexpr double kMaxMass = 1000.0;            ///< kg
  static constexpr std::size_t kMaxUrdfBytes = 16 << 20;  ///< the robot's URDF, read no further
  static constexpr double kMaxToleranceLength = 0.1;    ///< m, a [tolerance] sigma
  static constexpr double kMaxToleranceAngle = 10.0;    ///< degrees, a [tolerance] sigma
  static constexpr int kMaxExtends = 8;                 ///< files in one extends chain
};

/// One [[obstacles]] box: centred at `position`, turned by roll-pitch-yaw `rpy` (degrees).
struct WorksiteObstacle {
  std::string name;  ///< the box's name, as collision reports give it
  Eigen::Vector3d size = Eigen::Vector3d::Zero();      ///< m
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();       ///< degrees
};

/// [feed]: where the tile is taken (gco.cycle.Feed). Absent keys: the user's defaults.
struct WorksiteFeed {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, the grip, in the world frame
  std::optional<double> yaw;                           ///< degrees
  ///@{
  std::optional<double> lift, approach, slide, rail;   ///< m
  ///@}
};

/// [tool]: the suction tool (gco.cycle.Tool). Absent keys: the user's defaults.
struct WorksiteTool {
  std::optional<double> mass;                          ///< kg
  std::optional<Eigen::Vector3d> com;                  ///< m, in the flange frame
  std::optional<Eigen::Vector3d> inertia;              ///< kg m^2 at the com
  ///@{
  std::optional<int> vacuum_output, vacuum_switch;     ///< controller I/O numbers, 1-4096
  ///@}
  ///@{
  std::optional<double> switch_timeout, grip, settle, stop;  ///< s
  ///@}
  std::optional<double> retract;                       ///< m
};

/// [tolerance]: sigmas of the as-built departures (gco.asbuilt), 0 when absent.
struct WorksiteTolerance {
  double tee_offset = 0.0;     ///< m
  double tee_twist = 0.0;      ///< degrees
  double grid_offset = 0.0;    ///< m
  double grid_rotation = 0.0;  ///< degrees
  double plane_height = 0.0;   ///< m
  double tile_size = 0.0;      ///< m
  std::uint64_t seed = 0;      ///< seeds the as-built draws, one site per seed
};

/// A validated scene file. Cell (row, col) has its centre at
/// origin + ((col + 0.5) * module.x, (row + 0.5) * module.y) on the grid plane.
struct WorksiteDescription {
  std::string path;            ///< the scene file, absolute
  std::vector<std::string> extends;  ///< the files it extends, nearest first (absolute)
  // [grid]
  Eigen::Vector2d module = Eigen::Vector2d::Zero();  ///< m, (x, y) tee centre to tee centre
  ///@{
  int rows = 0, cols = 0;  ///< cells: rows along y, cols along x
  ///@}
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< m, the grid's lower corner
  double plane_height = 0.0;   ///< m, underside of the flanges
  ///@{
  double tee_width = 0.0, tee_depth = 0.0, flange_thickness = 0.0, web_thickness = 0.0;  ///< m
  ///@}
  // [slab]
  ///@{
  double slab_height = 0.0, slab_thickness = 0.0;    ///< m
  ///@}
  // [tile]
  Eigen::Vector3d tile_size = Eigen::Vector3d::Zero();  ///< m, x, y, thickness
  std::optional<double> tile_mass;                     ///< kg
  // [robot]
  std::string urdf;            ///< absolute path of a readable regular file holding a `<robot>`
  ///@{
  std::optional<std::string> base_link, tip_link;  ///< the chain's ends (absent: base_link, tcp)
  ///@}
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();  ///< m, under the grid plane
  std::optional<double> base_yaw;                      ///< degrees
  std::optional<Eigen::Vector3d> platform_size;        ///< m
  // [cells]
  ///@{
  std::vector<std::array<int, 2>> demonstration_cells, target_cells;  ///< (row, col)
  ///@}
  std::vector<WorksiteObstacle> obstacles;  ///< [[obstacles]], in file order
  WorksiteTolerance tolerance;  ///< [tolerance]: all 0 when absent (the drawing)
  std::optional<WorksiteFeed> feed;   ///< no [feed]: no cycle around the skill
  std::optional<WorksiteTool> tool;   ///< [tool]; absent: the user's defaults
};

/// The package's asset directory that `gco:` names resolve in: $GCO_ASSETS_DIR when set, else
/// the install's share/gco (the one this library was configured for; empty in the Python
/// module's build, whose callers pass the package's assets). An installed tree that moved
/// passes its own (find_package(gco) gives gco_DATA_DIR).
std::string default_assets_dir();

/// Reads and validates a scene file (at most WorksiteLimits::kMaxBytes, UTF-8, TOML; unknown
/// keys, missing keys, wrong types, non-finite or out-of-bound values, a tile that does not
/// rest on the flanges between the webs, cells outside the grid or listed twice, a URDF that
/// is not a readable URDF file, an extends cycle). Throws WorksiteError; never crashes on a
/// bad file (nesting is bounded by the parser). `assets_dir` empty: default_assets_dir().
WorksiteDescription load_worksite(const std::string& path, const std::string& assets_dir = "");

/// load_worksite of TOML text that stands for the file at `path` (relative paths resolve from
/// its directory; a message names `path`, and its line when `lines`: text made by a program
/// from another file has lines of its own, which would mislead).
WorksiteDescription parse_worksite(const std::string& text, const std::string& path,
                                   const std::string& assets_dir = "", bool lines = true);

}  // namespace gco
