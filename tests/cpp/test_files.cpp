// The file loaders (gco/worksite.hpp, gco/demonstration_files.hpp) against the bundled files and
// files written here: values as the text states them, one-line errors naming file, line and
// key, `extends` (one level, only the changed keys, cycles refused) and `gco:` asset names.
#include <gco/demonstration_files.hpp>
#include <gco/worksite.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using gco::load_worksite;
using gco::WorksiteError;

const std::string kAssets = GCO_ASSETS_DIR;
const std::string kScene = kAssets + "/scenes/ceiling_t24.toml";

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Dir {
  fs::path path;
  Dir() {
    path = fs::temp_directory_path() /
           ("gco-test-files-" + std::to_string(::getpid()) + "-" + std::to_string(std::rand()));
    fs::create_directories(path);
  }
  ~Dir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name, std::ios::binary) << text;
    return (path / name).string();
  }
};

// The bundled scene's text with its relative URDF made a `gco:` name: what a copied scene says.
std::string copied_scene() {
  return std::regex_replace(read(kScene), std::regex(R"("\.\./urdf/)"), "\"gco:");
}

std::string message_of(const std::string& path, const std::string& assets = kAssets) {
  try {
    load_worksite(path, assets);
  } catch (const WorksiteError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    return m;
  }
  ADD_FAILURE() << path << " loaded";
  return "";
}

TEST(Worksite, TheBundledSceneLoadsAsItsTextSays) {
  const auto w = load_worksite(kScene, kAssets);
  EXPECT_EQ(w.rows, 7);
  EXPECT_EQ(w.cols, 7);
  EXPECT_EQ(w.module, Eigen::Vector2d(0.6, 0.6));
  EXPECT_EQ(w.origin, Eigen::Vector2d(-2.1, -2.1));
  EXPECT_EQ(w.plane_height, 2.80);
  EXPECT_EQ(w.tile_size, Eigen::Vector3d(0.595, 0.595, 0.015));
  EXPECT_EQ(w.base_position, Eigen::Vector3d(0.0, 0.0, 0.60));
  ASSERT_TRUE(w.feed.has_value());
  EXPECT_EQ(*w.feed->yaw, 160.0);
  ASSERT_TRUE(w.tool.has_value());
  EXPECT_EQ(*w.tool->vacuum_output, 1);
  EXPECT_EQ(w.demonstration_cells.size(), 3u);
  EXPECT_EQ(w.target_cells.front(), (std::array<int, 2>{2, 5}));
  EXPECT_EQ(fs::path(w.urdf), fs::canonical(kAssets + "/urdf/kuka_kr120r2500pro.urdf"));
  EXPECT_TRUE(w.extends.empty());
}

TEST(Worksite, AnUnknownKeyNamesTheFileTheLineAndTheNearestKey) {
  Dir d;
  std::string text = copied_scene();
  text = std::regex_replace(text, std::regex("\nplane_height = "), "\nplane_hieght = ");
  const std::string path = d.write("typo.toml", text);
  const std::string m = message_of(path);
  EXPECT_EQ(m, path + ":11: unknown key 'grid.plane_hieght' in [grid]; did you mean 'plane_height'?");
}

TEST(Worksite, BadValuesAndBadTomlAreOneLineNeverACrash) {
  Dir d;
  const std::string scene = copied_scene();
  EXPECT_NE(message_of(d.write("a.toml", std::regex_replace(scene, std::regex("rows = 7"), "rows = 4")))
                .find(":8: grid.rows: must be in [5, 200] cells, got 4"),
            std::string::npos);
  EXPECT_NE(message_of(d.write("b.toml", "x = " + std::string(5000, '[') + std::string(5000, ']') + "\n"))
                .find("nested too deeply"),
            std::string::npos);
  EXPECT_NE(message_of(d.write("c.toml", "[grid\n")).find("c.toml:1: not valid TOML"), std::string::npos);
  EXPECT_NE(message_of(d.write("e.toml", scene + "\xff")).find("not UTF-8 (byte 0xff"), std::string::npos);
  EXPECT_NE(message_of((d.path / "missing.toml").string()).find("worksite file not found"), std::string::npos);
  EXPECT_NE(message_of(d.path.string()).find("not a regular file"), std::string::npos);
}

TEST(Worksite, GcoNamesResolveToThePackageAssetsSoACopiedSceneWorks) {
  Dir d;
  const std::string path = d.write("copy.toml", copied_scene());
  const auto w = load_worksite(path, kAssets);
  EXPECT_EQ(fs::path(w.urdf), fs::canonical(kAssets + "/urdf/kuka_kr120r2500pro.urdf"));
  // elsewhere the relative name is lost, the gco: name is not
  const std::string relative = d.write("relative.toml", read(kScene));
  EXPECT_NE(message_of(relative).find("robot.urdf: file not found"), std::string::npos);
  // a gco: name that is not an asset, or that climbs out of the assets, is refused by name
  const std::string bad = d.write("bad.toml", std::regex_replace(copied_scene(), std::regex("gco:kuka_kr120"), "gco:../kuka_kr120"));
  EXPECT_NE(message_of(bad).find("robot.urdf: 'gco:../kuka_kr120r2500pro.urdf' is not a file of the package's assets"),
            std::string::npos);
}

TEST(Worksite, AnExtendingSceneStatesOnlyTheChangedKeys) {
  Dir d;
  const auto base = load_worksite(kScene, kAssets);
  const std::string path = d.write("moved.toml",
                                   "extends = \"gco:ceiling_t24.toml\"\n"
                                   "[robot]\nbase_position = [0.3, -0.3, 0.60]\n"
                                   "[cells]\ntargets = [[2, 5]]\n");
  const auto w = load_worksite(path, kAssets);
  EXPECT_EQ(w.base_position, Eigen::Vector3d(0.3, -0.3, 0.60));
  EXPECT_EQ(w.target_cells, (std::vector<std::array<int, 2>>{{2, 5}}));
  // every other key as the base states it, the base's relative URDF from the base's directory
  EXPECT_EQ(w.demonstration_cells, base.demonstration_cells);
  EXPECT_EQ(w.tip_link, base.tip_link);
  EXPECT_EQ(w.base_yaw, base.base_yaw);
  EXPECT_EQ(w.urdf, base.urdf);
  EXPECT_EQ(w.tolerance.tee_twist, base.tolerance.tee_twist);
  EXPECT_EQ(w.feed->position, base.feed->position);
  ASSERT_EQ(w.extends.size(), 1u);
  EXPECT_EQ(fs::path(w.extends[0]), fs::canonical(kScene));
  // a problem in a changed key names the extending file and its line
  const std::string bad = d.write("bad.toml", "extends = \"gco:ceiling_t24.toml\"\n[robot]\nbase_yw = 1.0\n");
  EXPECT_EQ(message_of(bad), bad + ":3: unknown key 'robot.base_yw' in [robot]; did you mean 'base_yaw'?");
}

TEST(Worksite, ACycleOfExtendsIsRefusedInOneLine) {
  Dir d;
  const std::string a = d.write("a.toml", "extends = \"b.toml\"\n");
  const std::string b = d.write("b.toml", "# b\nextends = \"a.toml\"\n");
  const std::string self = d.write("self.toml", "extends = \"self.toml\"\n");
  const std::string m = message_of(a);
  EXPECT_NE(m.find(fs::canonical(b).string() + ":2: extends: a cycle: "), std::string::npos) << m;
  EXPECT_NE(m.find(" -> " + fs::canonical(a).string()), std::string::npos) << m;
  EXPECT_NE(message_of(self).find("self.toml:1: extends: a cycle"), std::string::npos);
  EXPECT_NE(message_of(d.write("none.toml", "extends = \"gco:nowhere.toml\"\n")).find("is not a file of the package's assets"),
            std::string::npos);
}

TEST(Demonstrations, TheBundledSetLoadsByCellFromItsCsvs) {
  const auto records = gco::load_demonstrations(GCO_DEMOS_DIR);
  ASSERT_EQ(records.size(), 12u);
  EXPECT_EQ(records.front().name, "cell_1_3_demo_0");
  EXPECT_EQ(records.front().cell, (std::array<int, 2>{1, 3}));
  EXPECT_EQ(records.back().cell, (std::array<int, 2>{5, 3}));
  for (const auto& r : records) {
    EXPECT_EQ(r.frame, "tcp");
    EXPECT_GT(r.demonstration.size(), 100);
  }
  // the first sample as the file's text writes it, read correctly rounded
  std::istringstream csv(read(std::string(GCO_DEMOS_DIR) + "/cell_1_3_demo_0.csv"));
  std::string line;
  std::getline(csv, line);  // # frame:
  std::getline(csv, line);  // header
  std::getline(csv, line);
  const std::string x = line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) - line.find(',') - 1);
  EXPECT_EQ(records.front().demonstration.positions(0, 0), std::strtod(x.c_str(), nullptr));
}

TEST(Demonstrations, ABadCsvIsOneLineNamingTheRow) {
  const std::string header = "# frame: tcp\nt,x,y,z,qx,qy,qz,qw\n";
  auto problem = [&](const std::string& body) {
    try {
      gco::parse_demonstration_csv(header + body, "d.csv");
    } catch (const gco::DemonstrationFileError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(problem("0,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1,5\n"), "d.csv: row 4: 9 fields, expected 8");
  EXPECT_EQ(problem("0,0,0,0,0,0,0,1\n1,1_0,0,0,0,0,0,1\n"),
            "d.csv: row 4: column 'x' is not a number ('1_0'; a decimal literal such as -1.5e-3)");
  EXPECT_EQ(problem("0,0,0,0,0,0,0,1\n1,nan,0,0,0,0,0,1\n"), "d.csv: row 4: column 'x' is not finite ('nan')");
  EXPECT_EQ(problem("0,0,0,0,0,0,0,1\n0,0,0,0,0,0,0,1\n"), "d.csv: row 4: time 0.0 does not increase (previous 0.0)");
  EXPECT_EQ(problem("0,0,0,0,0,0,0,2\n1,0,0,0,0,0,0,1\n"), "d.csv: row 3: quaternion norm 2.000000 is not 1");
  EXPECT_EQ(problem("0,0,0,0,0,0,0,1\n1,\"1\"x,0,0,0,0,0,1\n"), "d.csv: row 4: not CSV (Error: ',' expected after '\"')");
  // quoting as Python's csv reads it, CRLF and blank lines
  const auto r = gco::parse_demonstration_csv(header + "0,\"2.5\",0,0,0,0,0,1\r\n\r\n1,0,0,0,0,0,0,1\r\n", "d.csv");
  EXPECT_EQ(r.demonstration.positions(0, 0), 2.5);
  EXPECT_EQ(r.demonstration.size(), 2);
}

}  // namespace
