// Scene TOML files (gco/worksite.hpp): toml++ parses, the checks below validate, every problem
// one line naming the file, the line and the key, worded as the Python package always had it.
#include "gco/worksite.hpp"

#include "messages.hpp"

// GCC's from_chars reads floats correctly rounded (subnormals included); toml++ would otherwise
// fall back to a stream.
#define TOML_FLOAT_CHARCONV 1
#define TOML_HEADER_ONLY 1
#define TOML_EXCEPTIONS 0
#define TOML_ENABLE_FORMATTERS 0
#include <toml++/toml.h>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#ifndef GCO_INSTALL_ASSETS_DIR
#define GCO_INSTALL_ASSETS_DIR ""
#endif

namespace gco {
namespace {

namespace fs = std::filesystem;
using detail::py_float;
using detail::py_g;
using L = WorksiteLimits;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A problem and where: the node (or key) whose file and line the message names.
struct Problem {
  std::string message;
  toml::source_region at;
};

[[noreturn]] void fail_at(const toml::source_region& at, std::string message) {
  throw Problem{std::move(message), at};
}

// ---------------------------------------------------------------- Python's view of a value
std::string type_name(const toml::node& v) {
  switch (v.type()) {
    case toml::node_type::string: return "str";
    case toml::node_type::integer: return "int";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "bool";
    case toml::node_type::array: return "list";
    case toml::node_type::table: return "dict";
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "datetime";
    default: return "object";
  }
}

std::string show(const toml::node& v, int level = 0);

std::string show_items(const toml::array& a, int level) {
  if (level >= 3) return "[...]";
  std::string out = "[";
  std::size_t k = 0;
  for (const toml::node& item : a) {
    if (k == 4) {
      out += ", ...";
      break;
    }
    out += (k++ ? ", " : "") + show(item, level + 1);
  }
  return out + "]";
}

// A value as reprlib (at most 4 items, 3 levels, 40 characters a string) shows Python's.
std::string show(const toml::node& v, int level) {
  if (auto s = v.as_string()) return detail::cut(detail::py_str_repr(s->get()));
  if (auto i = v.as_integer()) return detail::cut(std::to_string(i->get()));
  if (auto f = v.as_floating_point()) return py_float(f->get());
  if (auto b = v.as_boolean()) return b->get() ? "True" : "False";
  if (auto a = v.as_array()) return show_items(*a, level);
  if (auto t = v.as_table()) {
    if (level >= 3) return "{...}";
    std::string out = "{";
    std::size_t k = 0;
    for (auto&& [key, item] : *t) {
      if (k == 4) {
        out += ", ...";
        break;
      }
      out += (k++ ? ", " : "") + detail::py_str_repr(key.str()) + ": " + show(item, level + 1);
    }
    return out + "}";
  }
  std::ostringstream s;
  if (auto d = v.as_date()) {
    s << "datetime.date(" << d->get().year << ", " << int(d->get().month) << ", "
      << int(d->get().day) << ")";
  } else if (auto t = v.as_time()) {
    s << "datetime.time(" << int(t->get().hour) << ", " << int(t->get().minute) << ")";
  } else if (v.is_date_time()) {
    s << "datetime.datetime(...)";
  }
  return s.str();
}

std::string show_cell(long long row, long long col) {
  return "(" + std::to_string(row) + ", " + std::to_string(col) + ")";
}

// ---------------------------------------------------------------- value checks
struct Ctx {
  std::string key;            // dotted, for the message: "grid.rows", "obstacles[0].size"
  toml::source_region at;     // where the key is
  [[noreturn]] void fail(const std::string& what) const { fail_at(at, key + ": " + what); }
};

double number(const Ctx& c, const toml::node& v, double lo, double hi, const char* unit) {
  double x;
  if (auto i = v.as_integer()) {
    x = static_cast<double>(i->get());
  } else if (auto f = v.as_floating_point()) {
    x = f->get();
  } else {
    c.fail("expected a number, got " + show(v) + " (" + type_name(v) + ")");
  }
  if (!(lo <= x && x <= hi)) {
    if (!std::isfinite(x)) c.fail("expected a finite number, got " + py_float(x));
    c.fail(show(v) + " is outside [" + py_g(lo) + ", " + py_g(hi) + "]" + unit);
  }
  return x;
}

double length(const Ctx& c, const toml::node& v) {
  const double x = number(c, v, -kInf, L::kMaxLength, " m");
  if (x < L::kMinLength) {
    c.fail(x <= 0 ? "must be > 0, got " + show(v)
                  : show(v) + " m is smaller than " + py_g(L::kMinLength) + " m");
  }
  return x;
}

double coord(const Ctx& c, const toml::node& v) {
  return number(c, v, -L::kMaxLength, L::kMaxLength, " m");
}

double angle(const Ctx& c, const toml::node& v) {
  return number(c, v, -L::kMaxAngle, L::kMaxAngle, " degrees");
}

template <int N, typename Item>
Eigen::Matrix<double, N, 1> vector(const Ctx& c, const toml::node& v, Item item) {
  const toml::array* a = v.as_array();
  if (a == nullptr || a->size() != N) {
    c.fail("expected a list of " + std::to_string(N) + " numbers, got " + show(v));
  }
  Eigen::Matrix<double, N, 1> out;
  for (int k = 0; k < N; ++k) out[k] = item(c, *a->get(static_cast<std::size_t>(k)));
  return out;
}

double height(const Ctx& c, const toml::node& v) {  // above the floor (z = 0)
  const double x = coord(c, v);
  if (x <= 0) c.fail("must be above the floor (> 0), got " + show(v));
  return x;
}

double mass(const Ctx& c, const toml::node& v) {
  const double x = number(c, v, -kInf, L::kMaxMass, " kg");
  if (x <= 0) c.fail("must be > 0, got " + show(v));
  return x;
}

double seconds(const Ctx& c, const toml::node& v) { return number(c, v, 0.0, 60.0, " s"); }

int io_number(const Ctx& c, const toml::node& v) {  // a controller's digital input or output
  auto i = v.as_integer();
  if (i == nullptr || i->get() < 1 || i->get() > 4096) {
    c.fail("expected an I/O number in [1, 4096], got " + show(v));
  }
  return static_cast<int>(i->get());
}

long long integer(const Ctx& c, const toml::node& v) {
  auto i = v.as_integer();
  if (i == nullptr) c.fail("expected an integer, got " + show(v) + " (" + type_name(v) + ")");
  return i->get();
}

// Names (obstacles, URDF links): printable ASCII without spaces or quotes, so that a name is
// safe in a message line, a plan file and the review page.
bool is_name(const std::string& s) {
  auto first = [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; };
  if (s.empty() || s.size() > 128 || !first(s[0]) || static_cast<unsigned char>(s[0]) >= 0x80)
    return false;
  return std::all_of(s.begin() + 1, s.end(), [&](char ch) {
    return static_cast<unsigned char>(ch) < 0x80 &&
           (first(ch) || std::strchr(".:/+-", ch) != nullptr);
  });
}

std::string name(const Ctx& c, const toml::node& v) {
  auto s = v.as_string();
  if (s == nullptr || !is_name(s->get())) {
    c.fail("expected a name of 1-128 letters, digits and _.:/+- (starting with a letter, a digit "
           "or _), got " + show(v));
  }
  return s->get();
}

std::string path_text(const Ctx& c, const toml::node& v) {
  auto s = v.as_string();
  if (s == nullptr || s->get().empty() || s->get().size() > 4096 ||
      !detail::py_printable(s->get())) {
    c.fail("expected a file path (a non-empty printable string), got " + show(v));
  }
  return s->get();
}

Eigen::Vector2d module_size(const Ctx& c, const toml::node& v) {  // one number or [x, y]
  if (v.is_array()) return vector<2>(c, v, length);
  const double x = length(c, v);
  return {x, x};
}

using Cells = std::vector<std::array<long long, 2>>;

Cells cell_list(const Ctx& c, const toml::node& v) {
  const toml::array* a = v.as_array();
  if (a == nullptr) c.fail("expected a list of [row, col], got " + show(v));
  Cells cells;
  for (const toml::node& item : *a) {
    const toml::array* pair = item.as_array();
    if (pair == nullptr || pair->size() != 2 || !pair->get(0)->is_integer() ||
        !pair->get(1)->is_integer()) {
      c.fail("expected [row, col] integers, got " + show(item));
    }
    const std::array<long long, 2> cell{pair->get(0)->as_integer()->get(),
                                         pair->get(1)->as_integer()->get()};
    if (std::find(cells.begin(), cells.end(), cell) != cells.end()) {
      c.fail("cell " + show_cell(cell[0], cell[1]) + " is listed twice");
    }
    cells.push_back(cell);
  }
  return cells;
}

// ---------------------------------------------------------------- keys
// The keys of each table, in the order they are checked.
const std::vector<std::string> kSections{"grid", "slab", "tile", "robot", "cells",
                                         "feed", "tool", "obstacles", "tolerance", "extends"};
const std::map<std::string, std::vector<std::string>> kKeys{
    {"grid", {"module", "rows", "cols", "origin", "plane_height", "tee_width", "tee_depth",
              "flange_thickness", "web_thickness"}},
    {"slab", {"height", "thickness"}},
    {"tile", {"size", "mass"}},
    {"robot", {"urdf", "base_link", "tip_link", "base_position", "base_yaw", "platform_size"}},
    {"cells", {"demonstration", "targets"}},
    {"feed", {"position", "yaw", "lift", "approach", "slide", "rail"}},
    {"tool", {"mass", "com", "inertia", "vacuum_output", "vacuum_switch", "switch_timeout",
              "grip", "settle", "retract", "stop"}},
    {"obstacles", {"name", "size", "position", "rpy"}},
    {"tolerance", {"tee_offset", "tee_twist", "grid_offset", "grid_rotation", "plane_height",
                   "tile_size", "seed"}},
};
// Keys a section cannot do without (the rest are optional); [cells], [feed], [tool] and
// [tolerance] may be left out whole.
const std::map<std::string, std::vector<std::string>> kRequired{
    {"grid", {"module", "rows", "cols", "origin", "plane_height", "tee_width", "tee_depth",
              "flange_thickness", "web_thickness"}},
    {"slab", {"height", "thickness"}},
    {"tile", {"size"}},
    {"robot", {"urdf", "base_position"}},
    {"feed", {"position"}},
    {"obstacles", {"name", "size", "position"}},
};

std::string dotted(const std::string& table, const std::string& key, int index = -1) {
  return (index < 0 ? table : table + "[" + std::to_string(index) + "]") + "." + key;
}

// The table's keys in the order the file wrote them (toml++ keeps them sorted).
std::vector<std::pair<const toml::key*, const toml::node*>> in_file_order(const toml::table& t) {
  std::vector<std::pair<const toml::key*, const toml::node*>> out;
  for (auto&& [k, v] : t) out.emplace_back(&k, &v);
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const auto& pa = a.first->source().begin;
    const auto& pb = b.first->source().begin;
    return std::make_pair(pa.line, pa.column) < std::make_pair(pb.line, pb.column);
  });
  return out;
}

const toml::source_region& where_key(const toml::key& k, const toml::node& v) {
  return k.source().begin.line > 0 ? k.source() : v.source();
}

// An unknown key, with the nearest valid one (difflib, as Python's get_close_matches).
[[noreturn]] void unknown(const toml::key& key, const toml::node& value, const std::string* table,
                          const std::vector<std::string>& valid, int index = -1) {
  const std::string k(key.str());
  const std::string shown = table == nullptr ? k : dotted(*table, k, index);
  std::string msg = "unknown key " + detail::cut(detail::py_str_repr(shown)) + " " +
                    (table == nullptr ? "at the top level" : "in [" + *table + "]");
  auto near = k.size() <= 128 ? detail::close_match(k, valid) : std::nullopt;
  if (near) {
    msg += "; did you mean " + detail::py_str_repr(*near) + "?";
  } else {
    if (table == nullptr) {
      for (const std::string& s : kSections) {
        auto it = kKeys.find(s);
        if (s != "obstacles" && s != "tolerance" && it != kKeys.end() &&
            std::find(it->second.begin(), it->second.end(), k) != it->second.end()) {
          msg += "; it is a key of [" + s + "]";
          break;
        }
      }
    }
    std::vector<std::string> sorted = valid;
    std::sort(sorted.begin(), sorted.end());
    msg += " (expected one of ";
    for (std::size_t i = 0; i < sorted.size(); ++i) msg += (i ? ", " : "") + sorted[i];
    msg += ")";
  }
  fail_at(where_key(key, value), msg);
}

void check_keys(const toml::table& t, const std::string& table,
                const std::vector<std::string>& valid, int index = -1) {
  for (const auto& [k, v] : in_file_order(t)) {
    if (std::find(valid.begin(), valid.end(), std::string(k->str())) == valid.end()) {
      unknown(*k, *v, &table, valid, index);
    }
  }
}

// A key of a table: its value, the message context (its dotted name, its line).
struct Field {
  const toml::node* value = nullptr;
  Ctx ctx;
};

Field field(const toml::table& t, const std::string& table, const std::string& key,
            int index = -1) {
  Field f;
  f.ctx.key = dotted(table, key, index);
  f.ctx.at = t.source();
  for (auto&& [k, v] : t) {
    if (k.str() == key) {
      f.value = &v;
      f.ctx.at = where_key(k, v);
    }
  }
  return f;
}

// ---------------------------------------------------------------- files
std::string errno_text(int e) { return std::strerror(e); }

std::string read_scene_bytes(const std::string& path, const std::string& where) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENOENT || e == ENOTDIR) throw WorksiteError("worksite file not found: " + where);
    throw WorksiteError(where + ": cannot read (" + errno_text(e) + ")");
  }
  if (!S_ISREG(st.st_mode)) {
    throw WorksiteError(where + ": not a regular file (a directory, a device or a pipe): not a "
                        "scene file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw WorksiteError(where + ": cannot read (" + errno_text(errno) + ")");
  std::string data(L::kMaxBytes + 1, '\0');
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  if (in.bad()) throw WorksiteError(where + ": cannot read (" + errno_text(errno) + ")");
  data.resize(static_cast<std::size_t>(in.gcount()));
  if (data.size() > L::kMaxBytes) {
    throw WorksiteError(where + ": larger than " + std::to_string(L::kMaxBytes) +
                        " bytes: not a scene file");
  }
  return data;
}

// toml++'s words for a parse error, in the file's terms.
std::string toml_problem(std::string_view description) {
  const std::string d(description);
  auto has = [&](const char* w) { return d.find(w) != std::string::npos; };
  if (has("nested")) return "nested too deeply (" + d + ")";
  if (has("numeric value too long")) return "a number of more than 126 characters (" + d + ")";
  if (has("not representable in 64 bits") || (has("exceeds length limit") && has("digits"))) {
    return "an integer of more than 64 bits (" + d + ")";
  }
  return d;
}

// The dotted key assigned on `line` of `text` ("grid.rows" for "rows = ..." under [grid]), ""
// when the line assigns none: names the key a value toml++ refuses belongs to.
std::string key_on_line(const std::string& text, std::size_t line) {
  std::istringstream in(text);
  std::string l, table;
  for (std::size_t n = 1; std::getline(in, l) && n <= line; ++n) {
    std::size_t i = l.find_first_not_of(" \t");
    if (i == std::string::npos) continue;
    if (l[i] == '[') {
      const std::size_t open = l.find_first_not_of("[ \t", i);
      const std::size_t close = l.find(']', i);
      table = open != std::string::npos && close != std::string::npos && close > open
                  ? l.substr(open, l.find_last_not_of(" \t", close - 1) + 1 - open)
                  : "";
      continue;
    }
    if (n != line) continue;
    std::size_t end = i;
    while (end < l.size() && (std::isalnum(static_cast<unsigned char>(l[end])) || l[end] == '_' ||
                              l[end] == '-'))
      ++end;
    if (end == i || l.find_first_not_of(" \t", end) == std::string::npos ||
        l[l.find_first_not_of(" \t", end)] != '=')
      return "";
    const std::string key = l.substr(i, end - i);
    return table.empty() ? key : table + "." + key;
  }
  return "";
}

// `path`: the file's path, which each node keeps as its source (paths it names resolve from
// it); `where`: the same for a message.
toml::table parse_text(const std::string& data, const std::string& path, const std::string& where) {
  const std::string bad = detail::utf8_problem(where, data);
  if (!bad.empty()) throw WorksiteError(bad);
  if (data.rfind("\xEF\xBB\xBF", 0) == 0) {  // TOML has no byte-order mark (tomllib agrees)
    throw WorksiteError(where + ":1: not valid TOML: a byte-order mark (U+FEFF) at the start");
  }
  toml::parse_result result = toml::parse(data, path);
  if (!result) {
    const toml::parse_error& e = result.error();
    const auto line = e.source().begin.line;
    const std::string key = line > 0 ? key_on_line(data, line) : "";
    throw WorksiteError(where + (line > 0 ? ":" + std::to_string(line) : "") + ": " +
                        (key.empty() ? "" : key + ": ") + "not valid TOML: " +
                        detail::one_line(toml_problem(e.description())));
  }
  return std::move(result).table();
}

toml::table parse_file(const std::string& path, const std::string& where) {
  return parse_text(read_scene_bytes(path, where), path, where);
}

std::string where_of(const toml::source_region& at, const std::string& fallback) {
  const std::string w = at.path ? detail::shown_path(*at.path) : fallback;
  return at.begin.line > 0 ? w + ":" + std::to_string(at.begin.line) : w;
}

// A file named by the scene: `gco:<name>` among the package's assets, else relative to the
// directory of the file that names it. Returns "" for a gco: name that is not there.
std::string resolve(const std::string& text, const std::string& named_in,
                    const std::string& assets, std::string* searched) {
  const std::string prefix = "gco:";
  if (text.rfind(prefix, 0) != 0) {
    const fs::path p(text);
    return p.is_absolute() ? p : fs::path(named_in).parent_path() / p;
  }
  const fs::path rel(text.substr(prefix.size()));
  for (const auto& part : rel) {
    if (part == ".." || rel.is_absolute() || rel.empty()) return "";
  }
  std::vector<fs::path> tries;
  if (std::distance(rel.begin(), rel.end()) == 1) {
    tries = {fs::path(assets) / "urdf" / rel, fs::path(assets) / "scenes" / rel};
  }
  tries.push_back(fs::path(assets) / rel);
  for (const auto& p : tries) {
    std::error_code ec;
    if (fs::exists(p, ec)) return p.lexically_normal();
  }
  if (searched != nullptr) *searched = assets;
  return "";
}

std::string absolute(const std::string& p) {
  std::error_code ec;
  fs::path out = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) throw ec;
  return out.string();
}

// robot.urdf as a readable regular file that holds a <robot>.
std::string urdf_file(const Field& f, const std::string& scene, const std::string& assets) {
  const std::string text = path_text(f.ctx, *f.value);
  std::string searched;
  const std::string named = resolve(text, scene, assets, &searched);
  if (named.empty()) {
    f.ctx.fail(detail::py_str_repr(text) + " is not a file of the package's assets (" +
               detail::shown_path(searched.empty() ? assets : searched) + ")");
  }
  std::string urdf;
  try {
    urdf = absolute(named);
  } catch (const std::error_code& ec) {
    f.ctx.fail("cannot read " + detail::cut(detail::py_str_repr(text)) + " (" + ec.message() + ")");
  }
  const std::string shown = detail::shown_path(urdf);
  struct stat st {};
  if (::stat(urdf.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENOENT) f.ctx.fail("file not found: " + shown);
    f.ctx.fail("cannot read " + detail::cut(detail::py_str_repr(text)) + " (" + errno_text(e) + ")");
  }
  if (S_ISDIR(st.st_mode)) f.ctx.fail(shown + " is a directory, not a URDF file");
  if (!S_ISREG(st.st_mode)) f.ctx.fail(shown + " is not a regular file (a device, a pipe or a socket)");
  if (static_cast<std::size_t>(st.st_size) > L::kMaxUrdfBytes) {
    f.ctx.fail(shown + " is larger than " + std::to_string(L::kMaxUrdfBytes) + " bytes: not a URDF");
  }
  std::ifstream in(urdf, std::ios::binary);
  std::string head(1 << 16, '\0');  // the root element is near the top
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (in.bad() || (!in && in.gcount() == 0 && st.st_size > 0)) {
    f.ctx.fail("cannot read " + detail::cut(detail::py_str_repr(text)) + " (" + errno_text(errno) + ")");
  }
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.find("<robot") == std::string::npos) f.ctx.fail(shown + " is not a URDF (no <robot> element)");
  return urdf;
}

// ---------------------------------------------------------------- extends
// `over` merged into `base`: tables key by key, any other value replaced. Nodes are moved, so
// each keeps the file and line it came from.
void merge(toml::table& base, toml::table&& over) {
  std::vector<toml::key> keys;
  for (auto&& [k, v] : over) keys.push_back(k);
  for (const toml::key& k : keys) {
    toml::node* v = over.get(k.str());
    toml::node* b = base.get(k.str());
    if (v->is_table() && b != nullptr && b->is_table()) {
      merge(*b->as_table(), std::move(*v->as_table()));
    } else {
      base.insert_or_assign(k, std::move(*v));
    }
  }
}

// The file's table with what it extends merged under it; `chain`: the files on the way here.
toml::table load_table(const std::string& path, const std::string& where, const std::string& assets,
                       std::vector<std::string>& chain, std::vector<std::string>& extended,
                       const std::string* text = nullptr) {
  toml::table t = text != nullptr ? parse_text(*text, path, where) : parse_file(path, where);
  toml::node* ext = t.get("extends");
  if (ext == nullptr) return t;
  toml::source_region at = ext->source();
  for (auto&& [k, v] : t) {
    if (k.str() == "extends") at = where_key(k, v);
  }
  const Ctx c{"extends", at};
  const std::string named_text = path_text(c, *ext);
  const std::string named = resolve(named_text, path, assets, nullptr);
  if (named.empty()) {
    c.fail(detail::py_str_repr(named_text) + " is not a file of the package's assets (" +
           detail::shown_path(assets) + ")");
  }
  std::string base;
  try {
    base = absolute(named);
  } catch (const std::error_code& ec) {
    c.fail("cannot read " + detail::cut(detail::py_str_repr(named_text)) + " (" + ec.message() + ")");
  }
  if (std::find(chain.begin(), chain.end(), base) != chain.end()) {
    std::string cycle;
    for (const std::string& f : chain) cycle += detail::shown_path(f) + " -> ";
    c.fail("a cycle: " + cycle + detail::shown_path(base));
  }
  if (static_cast<int>(chain.size()) >= L::kMaxExtends) {
    c.fail("more than " + std::to_string(L::kMaxExtends) + " files extend one another");
  }
  chain.push_back(base);
  extended.push_back(base);
  toml::table merged = load_table(base, detail::shown_path(base), assets, chain, extended);
  t.erase("extends");
  merge(merged, std::move(t));
  return merged;
}

// ---------------------------------------------------------------- the scene
WorksiteDescription validate(const toml::table& raw, const std::string& path,
                             const std::string& assets) {
  WorksiteDescription w;
  for (const auto& [k, v] : in_file_order(raw)) {
    if (std::find(kSections.begin(), kSections.end(), std::string(k->str())) == kSections.end()) {
      unknown(*k, *v, nullptr, kSections);
    }
  }
  std::map<std::string, const toml::table*> sec;
  for (const std::string s : {"grid", "slab", "tile", "robot", "cells", "feed", "tool"}) {
    const toml::node* n = raw.get(s);
    if (n == nullptr) {
      if (s == "cells" || s == "feed" || s == "tool") continue;
      fail_at({}, "missing section '[" + s + "]'");
    }
    if (!n->is_table()) fail_at(n->source(), "'" + s + "' must be a table, got " + show(*n));
    sec[s] = n->as_table();
    check_keys(*sec[s], s, kKeys.at(s));
    auto req = kRequired.find(s);
    for (const std::string& key : kKeys.at(s)) {
      const bool required = req != kRequired.end() &&
                            std::find(req->second.begin(), req->second.end(), key) != req->second.end();
      if (required && sec[s]->get(key) == nullptr) {
        fail_at(sec[s]->source(), "missing key '" + s + "." + key + "'");
      }
    }
  }
  auto F = [&](const std::string& s, const std::string& key) { return field(*sec[s], s, key); };

  // [grid]
  long long grid_rows = 0, grid_cols = 0;
  {
    w.module = module_size(F("grid", "module").ctx, *F("grid", "module").value);
    const Field rows = F("grid", "rows"), cols = F("grid", "cols");
    const long long r = integer(rows.ctx, *rows.value), c = integer(cols.ctx, *cols.value);
    w.origin = vector<2>(F("grid", "origin").ctx, *F("grid", "origin").value, coord);
    w.plane_height = height(F("grid", "plane_height").ctx, *F("grid", "plane_height").value);
    w.tee_width = length(F("grid", "tee_width").ctx, *F("grid", "tee_width").value);
    w.tee_depth = length(F("grid", "tee_depth").ctx, *F("grid", "tee_depth").value);
    w.flange_thickness = length(F("grid", "flange_thickness").ctx, *F("grid", "flange_thickness").value);
    w.web_thickness = length(F("grid", "web_thickness").ctx, *F("grid", "web_thickness").value);
    grid_rows = r;
    grid_cols = c;
  }
  // [slab], [tile]
  const Field slab_height = F("slab", "height");
  w.slab_height = height(slab_height.ctx, *slab_height.value);
  w.slab_thickness = length(F("slab", "thickness").ctx, *F("slab", "thickness").value);
  const Field tile_size = F("tile", "size");
  w.tile_size = vector<3>(tile_size.ctx, *tile_size.value, length);
  if (const Field m = F("tile", "mass"); m.value) w.tile_mass = mass(m.ctx, *m.value);
  // [robot]
  const Field urdf = F("robot", "urdf");
  path_text(urdf.ctx, *urdf.value);
  if (const Field f = F("robot", "base_link"); f.value) w.base_link = name(f.ctx, *f.value);
  if (const Field f = F("robot", "tip_link"); f.value) w.tip_link = name(f.ctx, *f.value);
  const Field base = F("robot", "base_position");
  w.base_position = vector<3>(base.ctx, *base.value, coord);
  if (const Field f = F("robot", "base_yaw"); f.value) w.base_yaw = angle(f.ctx, *f.value);
  if (const Field f = F("robot", "platform_size"); f.value) {
    w.platform_size = vector<3>(f.ctx, *f.value, length);
  }
  // [cells]
  Field demo_cells, target_cells;
  Cells demo_list, target_list;
  if (sec.count("cells")) {
    demo_cells = F("cells", "demonstration");
    target_cells = F("cells", "targets");
    if (demo_cells.value) demo_list = cell_list(demo_cells.ctx, *demo_cells.value);
    if (target_cells.value) target_list = cell_list(target_cells.ctx, *target_cells.value);
  }
  // [feed], [tool]
  Field feed_position;
  if (sec.count("feed")) {
    WorksiteFeed feed;
    feed_position = F("feed", "position");
    feed.position = vector<3>(feed_position.ctx, *feed_position.value, coord);
    if (const Field f = F("feed", "yaw"); f.value) feed.yaw = angle(f.ctx, *f.value);
    for (auto [key, out] : {std::pair{"lift", &feed.lift}, {"approach", &feed.approach},
                            {"slide", &feed.slide}, {"rail", &feed.rail}}) {
      if (const Field f = F("feed", key); f.value) *out = length(f.ctx, *f.value);
    }
    w.feed = feed;
  }
  if (sec.count("tool")) {
    WorksiteTool tool;
    auto opt = [&](const char* key) { return F("tool", key); };
    if (const Field f = opt("mass"); f.value) tool.mass = mass(f.ctx, *f.value);
    if (const Field f = opt("com"); f.value) tool.com = vector<3>(f.ctx, *f.value, coord);
    if (const Field f = opt("inertia"); f.value) tool.inertia = vector<3>(f.ctx, *f.value, length);
    if (const Field f = opt("vacuum_output"); f.value) tool.vacuum_output = io_number(f.ctx, *f.value);
    if (const Field f = opt("vacuum_switch"); f.value) tool.vacuum_switch = io_number(f.ctx, *f.value);
    for (auto [key, out] : {std::pair{"switch_timeout", &tool.switch_timeout},
                            {"grip", &tool.grip}, {"settle", &tool.settle}}) {
      if (const Field f = opt(key); f.value) *out = seconds(f.ctx, *f.value);
    }
    if (const Field f = opt("retract"); f.value) tool.retract = length(f.ctx, *f.value);
    if (const Field f = opt("stop"); f.value) tool.stop = seconds(f.ctx, *f.value);
    w.tool = tool;
  }

  // the geometry
  auto fail = [&](const std::string& s, const std::string& key, const std::string& what) {
    const Field f = F(s, key);
    fail_at(f.ctx.at, s + "." + key + ": " + what);
  };
  for (const char* key : {"rows", "cols"}) {
    const long long n = key[0] == 'r' ? grid_rows : grid_cols;
    if (n < 5 || n > L::kMaxGridSide) {
      const Field f = F("grid", key);
      f.ctx.fail("must be in [5, " + std::to_string(L::kMaxGridSide) + "] cells, got " + show(*f.value));
    }
  }
  w.rows = static_cast<int>(grid_rows);
  w.cols = static_cast<int>(grid_cols);
  if (static_cast<long long>(w.rows) * w.cols > L::kMaxGridCells) {
    fail("grid", "cols", "rows x cols must be at most " + std::to_string(L::kMaxGridCells) +
                             " cells, got " + std::to_string(w.rows) + " x " + std::to_string(w.cols));
  }
  const Eigen::Vector2d far = w.origin.cwiseAbs() + Eigen::Vector2d(w.cols, w.rows).cwiseProduct(w.module);
  if (far.maxCoeff() > L::kMaxLength) {
    fail("grid", "module", "the grid reaches " + py_g(far.maxCoeff()) + " m from the origin, beyond " +
                               py_g(L::kMaxLength) + " m");
  }
  if (w.tee_width >= w.module.minCoeff()) fail("grid", "tee_width", "must be smaller than grid.module");
  if (w.flange_thickness >= w.tee_depth) {
    fail("grid", "flange_thickness", "must be smaller than grid.tee_depth");
  }
  if (w.web_thickness >= w.tee_width) fail("grid", "web_thickness", "must be smaller than grid.tee_width");
  char buf[64];
  for (int axis = 0; axis < 2; ++axis) {  // the tile's x side lies along the cell's x side
    const std::string n = axis == 0 ? "x" : "y";
    const double side = w.tile_size[axis], m = w.module[axis];
    if (side > m) {
      fail("tile", "size", py_float(side) + " (" + n + ") is larger than the module " + py_float(m) +
                               " (" + n + ")");
    }
    const double between_webs = m - w.web_thickness;
    if (side >= between_webs) {
      std::snprintf(buf, sizeof buf, "%.4f", between_webs);
      fail("tile", "size", py_float(side) + " (" + n + ") does not fit between the webs (" + buf +
                               " apart)");
    }
    const double opening = m - w.tee_width;
    if (side <= opening) {
      std::snprintf(buf, sizeof buf, "%.4f", opening);
      fail("tile", "size", py_float(side) + " (" + n + ") is not larger than the opening " + buf +
                               ": it would fall through instead of resting on the flanges");
    }
  }
  if (w.tile_size[2] >= w.tee_depth * 4) {
    fail("tile", "size", "thickness " + py_float(w.tile_size[2]) + " implausible for the tee depth");
  }
  if (w.slab_height <= w.plane_height + w.tee_depth + std::min(w.tile_size[0], w.tile_size[1]) / 2) {
    fail("slab", "height", "the plenum is too shallow to tilt a tile above the grid");
  }
  w.urdf = urdf_file(urdf, urdf.value->source().path ? *urdf.value->source().path : path, assets);
  if (w.base_position[2] >= w.plane_height) {
    fail("robot", "base_position", "the base must be under the grid plane");
  }
  for (const auto& [f, cells, out] :
       {std::tuple{&demo_cells, &demo_list, &w.demonstration_cells},
        {&target_cells, &target_list, &w.target_cells}}) {
    for (const auto& [row, col] : *cells) {
      if (!(0 <= row && row < w.rows && 0 <= col && col < w.cols)) {
        f->ctx.fail("cell " + show_cell(row, col) + " outside the " + std::to_string(w.rows) +
                    " x " + std::to_string(w.cols) + " grid");
      }
      out->push_back({static_cast<int>(row), static_cast<int>(col)});
    }
  }
  {
    std::vector<std::array<int, 2>> overlap;
    for (const auto& c : w.demonstration_cells) {
      if (std::find(w.target_cells.begin(), w.target_cells.end(), c) != w.target_cells.end()) {
        overlap.push_back(c);
      }
    }
    std::sort(overlap.begin(), overlap.end());
    if (!overlap.empty()) {
      std::string list = "[";
      for (std::size_t i = 0; i < overlap.size(); ++i) {
        list += (i ? ", " : "") + show_cell(overlap[i][0], overlap[i][1]);
      }
      fail("cells", "targets", list + "] are also demonstration cells");
    }
  }

  // [[obstacles]]
  if (const toml::node* obs = raw.get("obstacles")) {
    const toml::array* a = obs->as_array();
    if (a == nullptr) {
      fail_at(obs->source(), "obstacles: expected an array of tables ([[obstacles]]), got " + show(*obs));
    }
    std::set<std::string> names;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const int k = static_cast<int>(i);
      const toml::node& ob = *a->get(i);
      if (!ob.is_table()) {
        fail_at(ob.source(), "obstacles[" + std::to_string(i) + "]: expected a table, got " + show(ob));
      }
      const toml::table& t = *ob.as_table();
      check_keys(t, "obstacles", kKeys.at("obstacles"), k);
      WorksiteObstacle o;
      for (const std::string key : {"name", "size", "position", "rpy"}) {
        const Field f = field(t, "obstacles", key, k);
        if (f.value == nullptr) {
          if (key == "rpy") continue;
          fail_at(t.source(), "missing key 'obstacles[" + std::to_string(i) + "]." + key + "'");
        }
        if (key == "name") o.name = name(f.ctx, *f.value);
        if (key == "size") o.size = vector<3>(f.ctx, *f.value, length);
        if (key == "position") o.position = vector<3>(f.ctx, *f.value, coord);
        if (key == "rpy") o.rpy = vector<3>(f.ctx, *f.value, angle);
      }
      const bool twice = names.count(o.name) > 0;
      const bool taken = o.name.rfind("main_tee_", 0) == 0 || o.name.rfind("cross_tee_", 0) == 0 ||
                         o.name == "slab" || o.name == "tile" || o.name.rfind("feed_", 0) == 0;
      if (twice || taken) {
        const Field f = field(t, "obstacles", "name", k);
        fail_at(f.ctx.at, "obstacles[" + std::to_string(i) + "].name: '" + o.name + "' is already used" +
                              (twice ? "" : " (by the grid, the slab, the tile or the feed)"));
      }
      names.insert(o.name);
      w.obstacles.push_back(o);
    }
  }

  // [tolerance]
  if (const toml::node* tol = raw.get("tolerance")) {
    if (!tol->is_table()) fail_at(tol->source(), "'tolerance' must be a table, got " + show(*tol));
    const toml::table& t = *tol->as_table();
    check_keys(t, "tolerance", kKeys.at("tolerance"));
    auto sigma = [&](const char* key, double& out, bool is_angle) {
      const Field f = field(t, "tolerance", key);
      if (f.value) {
        out = number(f.ctx, *f.value, 0.0, is_angle ? L::kMaxToleranceAngle : L::kMaxToleranceLength,
                     is_angle ? " degrees" : " m");
      }
    };
    sigma("tee_offset", w.tolerance.tee_offset, false);
    sigma("tee_twist", w.tolerance.tee_twist, true);
    sigma("grid_offset", w.tolerance.grid_offset, false);
    sigma("grid_rotation", w.tolerance.grid_rotation, true);
    sigma("plane_height", w.tolerance.plane_height, false);
    sigma("tile_size", w.tolerance.tile_size, false);
    const Field seed = field(t, "tolerance", "seed");
    if (seed.value) {
      auto i = seed.value->as_integer();
      if (i == nullptr || i->get() < 0) {
        seed.ctx.fail("expected an integer in [0, 2^63), got " + show(*seed.value));
      }
      w.tolerance.seed = static_cast<std::uint64_t>(i->get());
    }
  }
  if (w.feed && w.feed->position[2] < 0.05) {
    fail("feed", "position", "the grip must be at least 0.05 m above the robot's base (its post "
                             "stands on the platform), got z = " + py_g(w.feed->position[2]));
  }
  return w;
}

}  // namespace

std::string default_assets_dir() {
  if (const char* env = std::getenv("GCO_ASSETS_DIR"); env != nullptr && *env != '\0') return env;
  return GCO_INSTALL_ASSETS_DIR;
}

namespace {

WorksiteDescription load(const std::string& path, const std::string& assets_dir,
                         const std::string* text, bool lines) {
  const std::string where = detail::shown_path(path);
  const std::string assets = assets_dir.empty() ? default_assets_dir() : assets_dir;
  std::string top;
  try {
    top = absolute(path);
  } catch (const std::error_code& ec) {
    throw WorksiteError(where + ": cannot read (" + ec.message() + ")");
  }
  std::vector<std::string> chain{top}, extended;
  try {
    const toml::table raw = load_table(path, where, assets, chain, extended, text);
    WorksiteDescription w = validate(raw, path, assets);
    w.path = top;
    w.extends = extended;
    return w;
  } catch (const Problem& p) {
    toml::source_region at = p.at;
    if (!lines) at.begin.line = 0;
    throw WorksiteError(where_of(at, where) + ": " + detail::one_line(p.message));
  } catch (const std::bad_alloc&) {
    throw WorksiteError(where + ": out of memory while reading the scene");
  }
}

}  // namespace

WorksiteDescription load_worksite(const std::string& path, const std::string& assets_dir) {
  return load(path, assets_dir, nullptr, true);
}

WorksiteDescription parse_worksite(const std::string& text, const std::string& path,
                                   const std::string& assets_dir, bool lines) {
  if (text.size() > L::kMaxBytes) {
    throw WorksiteError(detail::shown_path(path) + ": larger than " + std::to_string(L::kMaxBytes) +
                        " bytes: not a scene file");
  }
  try {
    return load(path, assets_dir, &text, lines);
  } catch (const WorksiteError& e) {
    if (lines) throw;
    // a TOML error of the made text: its line is the program's, not the file's
    std::string m = e.what();
    const std::string where = detail::shown_path(path) + ":";
    if (m.rfind(where, 0) == 0 && m.size() > where.size() && std::isdigit(static_cast<unsigned char>(m[where.size()]))) {
      const std::size_t colon = m.find(':', where.size());
      m = detail::shown_path(path) + m.substr(colon);
    }
    throw WorksiteError(m);
  }
}

}  // namespace gco
