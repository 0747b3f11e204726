// gco.load_worksite: scene files read in the core (gco/worksite.hpp); gco.worksite builds its
// Worksite from the description.
#include "common.hpp"

#include <gco/demonstration_files.hpp>
#include <gco/worksite.hpp>

namespace gco::bindings {

namespace {

// An array of any values (NaN and inf included: the check names them) with `cols` columns.
RowMatrix any_matrix(const py::handle& obj, const std::string& name, Eigen::Index cols) {
  auto a = float_array_arg(obj, name);
  const bool vector = cols == 1 && a.ndim() == 1;
  if (!vector && (a.ndim() != 2 || a.shape(1) != cols)) {
    throw py::value_error(name + ": expected shape (n, " + std::to_string(cols) + ")");
  }
  RowMatrix out(a.shape(0), cols);
  std::copy(a.data(), a.data() + a.size(), out.data());
  return out;
}

}  // namespace

void bind_files(py::module_& m) {
  py::class_<WorksiteObstacle>(m, "WorksiteObstacle", R"doc(
One [[obstacles]] box of a scene file: name, size (m), position (m), rpy (degrees).
)doc")
      .def_readonly("name", &WorksiteObstacle::name)
      .def_readonly("size", &WorksiteObstacle::size)
      .def_readonly("position", &WorksiteObstacle::position)
      .def_readonly("rpy", &WorksiteObstacle::rpy);

  py::class_<WorksiteFeed>(m, "WorksiteFeed", R"doc(
[feed] of a scene file: position (m); yaw (degrees), lift, approach, slide, rail (m), each None
when the file leaves it out.
)doc")
      .def_readonly("position", &WorksiteFeed::position)
      .def_readonly("yaw", &WorksiteFeed::yaw)
      .def_readonly("lift", &WorksiteFeed::lift)
      .def_readonly("approach", &WorksiteFeed::approach)
      .def_readonly("slide", &WorksiteFeed::slide)
      .def_readonly("rail", &WorksiteFeed::rail);

  py::class_<WorksiteTool>(m, "WorksiteTool", R"doc(
[tool] of a scene file, each key None when the file leaves it out.
)doc")
      .def_readonly("mass", &WorksiteTool::mass)
      .def_readonly("com", &WorksiteTool::com)
      .def_readonly("inertia", &WorksiteTool::inertia)
      .def_readonly("vacuum_output", &WorksiteTool::vacuum_output)
      .def_readonly("vacuum_switch", &WorksiteTool::vacuum_switch)
      .def_readonly("switch_timeout", &WorksiteTool::switch_timeout)
      .def_readonly("grip", &WorksiteTool::grip)
      .def_readonly("settle", &WorksiteTool::settle)
      .def_readonly("retract", &WorksiteTool::retract)
      .def_readonly("stop", &WorksiteTool::stop);

  py::class_<WorksiteTolerance>(m, "WorksiteTolerance", R"doc(
[tolerance] of a scene file: sigmas in m, tee_twist and grid_rotation in degrees, 0 when left
out; seed.
)doc")
      .def_readonly("tee_offset", &WorksiteTolerance::tee_offset)
      .def_readonly("tee_twist", &WorksiteTolerance::tee_twist)
      .def_readonly("grid_offset", &WorksiteTolerance::grid_offset)
      .def_readonly("grid_rotation", &WorksiteTolerance::grid_rotation)
      .def_readonly("plane_height", &WorksiteTolerance::plane_height)
      .def_readonly("tile_size", &WorksiteTolerance::tile_size)
      .def_readonly("seed", &WorksiteTolerance::seed);

  py::class_<WorksiteDescription>(m, "WorksiteDescription", R"doc(
A validated scene file, its values as the file states them (m, degrees). gco.worksite.Worksite
is built from it.
)doc")
      .def_readonly("path", &WorksiteDescription::path)
      .def_readonly("extends", &WorksiteDescription::extends)
      .def_readonly("module", &WorksiteDescription::module)
      .def_readonly("rows", &WorksiteDescription::rows)
      .def_readonly("cols", &WorksiteDescription::cols)
      .def_readonly("origin", &WorksiteDescription::origin)
      .def_readonly("plane_height", &WorksiteDescription::plane_height)
      .def_readonly("tee_width", &WorksiteDescription::tee_width)
      .def_readonly("tee_depth", &WorksiteDescription::tee_depth)
      .def_readonly("flange_thickness", &WorksiteDescription::flange_thickness)
      .def_readonly("web_thickness", &WorksiteDescription::web_thickness)
      .def_readonly("slab_height", &WorksiteDescription::slab_height)
      .def_readonly("slab_thickness", &WorksiteDescription::slab_thickness)
      .def_readonly("tile_size", &WorksiteDescription::tile_size)
      .def_readonly("tile_mass", &WorksiteDescription::tile_mass)
      .def_readonly("urdf", &WorksiteDescription::urdf)
      .def_readonly("base_link", &WorksiteDescription::base_link)
      .def_readonly("tip_link", &WorksiteDescription::tip_link)
      .def_readonly("base_position", &WorksiteDescription::base_position)
      .def_readonly("base_yaw", &WorksiteDescription::base_yaw)
      .def_readonly("platform_size", &WorksiteDescription::platform_size)
      .def_readonly("demonstration_cells", &WorksiteDescription::demonstration_cells)
      .def_readonly("target_cells", &WorksiteDescription::target_cells)
      .def_readonly("obstacles", &WorksiteDescription::obstacles)
      .def_readonly("tolerance", &WorksiteDescription::tolerance)
      .def_readonly("feed", &WorksiteDescription::feed)
      .def_readonly("tool", &WorksiteDescription::tool);

  py::class_<WorksiteLimits>(m, "WorksiteLimits", R"doc(
Bounds of what a scene file may say (gco/worksite.hpp).
)doc")
      .def_readonly_static("max_bytes", &WorksiteLimits::kMaxBytes)
      .def_readonly_static("max_grid_side", &WorksiteLimits::kMaxGridSide)
      .def_readonly_static("max_grid_cells", &WorksiteLimits::kMaxGridCells)
      .def_readonly_static("max_length", &WorksiteLimits::kMaxLength)
      .def_readonly_static("min_length", &WorksiteLimits::kMinLength)
      .def_readonly_static("max_angle", &WorksiteLimits::kMaxAngle)
      .def_readonly_static("max_mass", &WorksiteLimits::kMaxMass)
      .def_readonly_static("max_urdf_bytes", &WorksiteLimits::kMaxUrdfBytes)
      .def_readonly_static("max_extends", &WorksiteLimits::kMaxExtends);

  py::class_<DemonstrationRecord>(m, "DemonstrationRecord", R"doc(
One demonstration as its file states it: name, cell ((-1, -1) when its file name has none),
frame (the link whose poses these are) and the demonstration.
)doc")
      .def_readonly("name", &DemonstrationRecord::name)
      .def_readonly("cell", &DemonstrationRecord::cell)
      .def_readonly("frame", &DemonstrationRecord::frame)
      .def_readonly("demonstration", &DemonstrationRecord::demonstration);

  m.def(
      "parse_demonstration_csv",
      [](const py::bytes& data, const std::string& where) {
        std::string bytes = data;
        py::gil_scoped_release release;
        return parse_demonstration_csv(bytes, where);
      },
      py::arg("data"), py::arg("where"), R"doc(
The demonstration in the bytes of a CSV file (gco/demonstration_files.hpp); ValueError naming
``where`` and the row.
)doc");
  m.def("load_demonstration_csv", &load_demonstration_csv, py::arg("path"),
        "Reads one demonstration CSV file; ValueError naming the file and the row.",
        py::call_guard<py::gil_scoped_release>());
  m.def("load_demonstration_files", &load_demonstrations, py::arg("path"),
        "The demonstrations of a bundle directory's cell_R_C_*.csv files (sorted by name), or "
        "of one CSV file, as the files state them (frame not converted).",
        py::call_guard<py::gil_scoped_release>());
  m.def("bundle_csv_files", &bundle_csv_files, py::arg("directory"),
        "A bundle directory's CSVs, sorted by name; ValueError for one without a cell in its "
        "name.",
        py::call_guard<py::gil_scoped_release>());
  m.def("bundle_csv_cell", &bundle_csv_cell, py::arg("path"),
        "The (row, col) in a bundle CSV's name cell_<row>_<col>_<name>.csv; ValueError otherwise.");
  m.def(
      "check_demonstration_rows",
      [](const std::string& where, const py::handle& time, const py::handle& positions,
         const py::handle& orientations, long long first_row, const std::vector<long long>& lines) {
        const Eigen::VectorXd t = any_matrix(time, "time", 1).col(0);
        const Positions p = any_matrix(positions, "positions", 3);
        const Quaternions q = any_matrix(orientations, "orientations", 4);
        check_demonstration_rows(where, t, p, q, first_row, lines);
      },
      py::arg("where"), py::arg("time"), py::arg("positions"), py::arg("orientations"),
      py::arg("first_row") = 2, py::arg("lines") = std::vector<long long>{}, R"doc(
The checks every demonstration's rows pass (at least 2 samples, finite, within bounds, unit
quaternions, increasing time); ValueError naming ``where`` and the row (``lines[i]``, else
``first_row + i``).
)doc");

  m.def("default_assets_dir", &default_assets_dir, R"doc(
Where ``gco:`` names resolve for the C++ library: $GCO_ASSETS_DIR, else the install's share/gco.
)doc");
  m.def(
      "load_worksite", [](const std::string& path, const std::string& assets_dir) {
        return load_worksite(path, assets_dir);
      },
      py::arg("path"), py::arg("assets_dir") = "", R"doc(
Reads and validates a scene TOML file (gco/worksite.hpp): ``extends`` and ``gco:`` names
resolved (``assets_dir``: the package's assets; empty: default_assets_dir()).

Raises
------
ValueError
    One line, "<file>:<line>: <key>: <what>", for every problem with the file.
)doc",
      py::call_guard<py::gil_scoped_release>());
  m.def(
      "parse_worksite",
      [](const std::string& text, const std::string& path, const std::string& assets_dir,
         bool lines) { return parse_worksite(text, path, assets_dir, lines); },
      py::arg("text"), py::arg("path"), py::arg("assets_dir") = "", py::arg("lines") = true,
      R"doc(
load_worksite of TOML text standing for the file at ``path`` (its directory resolves relative
paths; messages name ``path``, and its lines when ``lines``).
)doc",
      py::call_guard<py::gil_scoped_release>());
}

}  // namespace gco::bindings
