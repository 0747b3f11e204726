// The files the Python package reads, read in C++: a scene (TOML) and the bundled demonstration
// set, both from the installed share/gco (gco_DATA_DIR of find_package(gco)). Learns the skill of
// the demonstration cell nearest cell (2, 5) from its CSVs (preprocess: RDP, resampling, DTW).
//
//   03_from_files [scene.toml [demos-dir]]
//
// Planning the cell and writing its plan file stays with `gco plan` for now: the worksite's
// boxes (Worksite.boxes), the adaptation steps around the planner and the plan file writer
// (with its content hashes) are Python.
#include <gco/gco.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  const std::string data = GCO_DATA_DIR;
  const std::string scene_file = argc > 1 ? argv[1] : data + "/scenes/ceiling_t24.toml";
  const std::string demos_dir = argc > 2 ? argv[2] : data + "/demos";
  try {
    const gco::WorksiteDescription ws = gco::load_worksite(scene_file, data);
    std::printf("scene %s: %d x %d cells of %.3f x %.3f m, grid plane at z = %.3f m, %zu obstacles, "
                "robot %s\n",
                ws.path.c_str(), ws.rows, ws.cols, ws.module.x(), ws.module.y(), ws.plane_height,
                ws.obstacles.size(), ws.urdf.c_str());
    const std::vector<gco::DemonstrationRecord> records = gco::load_demonstrations(demos_dir);
    std::printf("%zu demonstrations in %s\n", records.size(), demos_dir.c_str());

    // the demonstration cell nearest the target (2, 5) on the grid (gco chooses by bearing and
    // reach from the base; the nearest centre is enough to show the files at work)
    const std::array<int, 2> target{2, 5};
    std::array<int, 2> cell = ws.demonstration_cells.front();
    for (const auto& c : ws.demonstration_cells) {
      if (std::hypot(c[0] - target[0], c[1] - target[1]) < std::hypot(cell[0] - target[0], cell[1] - target[1])) {
        cell = c;
      }
    }
    std::vector<gco::Demonstration> demos;
    for (const auto& r : records) {
      if (r.cell == cell) demos.push_back(r.demonstration);
    }
    gco::PreprocessOptions pre;
    pre.samples = 1500;
    const gco::Preprocessed learnt = gco::preprocess(demos, pre);
    std::printf("skill of cell (%d, %d): %zu demonstrations aligned to %ld samples\n", cell[0], cell[1],
                learnt.aligned.demonstrations(), static_cast<long>(learnt.aligned.samples()));
    return learnt.aligned.demonstrations() > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "03_from_files: %s\n", e.what());
    return 2;
  }
}
