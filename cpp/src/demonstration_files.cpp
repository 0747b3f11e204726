// Demonstration CSVs and bundle directories (gco/demonstration_files.hpp): read as Python's csv
// module reads them (strict), every problem one line naming the file and the row, worded as the
// Python package always had it.
#include "gco/demonstration_files.hpp"

#include "messages.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>

namespace gco {
namespace {

namespace fs = std::filesystem;
using L = DemonstrationLimits;
using detail::py_float;
using detail::py_g;

const char* const kColumns[8] = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};

[[noreturn]] void fail(const std::string& message) { throw DemonstrationFileError(message); }

// Python's repr of a field, cut to about n characters (a huge field makes a short message).
std::string short_repr(const std::string& s, std::size_t n = 40) {
  if (s.size() <= n) return detail::py_str_repr(s);
  return detail::py_str_repr(s.substr(0, n)) + "... (" + std::to_string(s.size()) + " characters)";
}

std::string strip(const std::string& s, const char* chars = " \t\n\r\v\f") {
  const std::size_t a = s.find_first_not_of(chars);
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(chars) + 1 - a);
}

// A link name: what a `# frame:` line may name.
bool is_link(const std::string& s) {
  if (s.empty() || s.size() > 128) return false;
  auto alpha = [](unsigned char c) { return std::isalpha(c) || c == '_'; };
  if (!alpha(static_cast<unsigned char>(s[0])) || static_cast<unsigned char>(s[0]) >= 0x80) return false;
  return std::all_of(s.begin() + 1, s.end(), [&](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return c < 0x80 && (std::isalnum(c) || c == '_' || c == '.' || c == '-');
  });
}

// A decimal literal: [ \t]*[+-]?(digits[.digits?] | .digits)([eE][+-]?digits)?[ \t]*
bool is_decimal(const std::string& s) {
  std::size_t i = 0, n = s.size();
  auto digits = [&] {
    const std::size_t a = i;
    while (i < n && s[i] >= '0' && s[i] <= '9') ++i;
    return i > a;
  };
  while (i < n && (s[i] == ' ' || s[i] == '\t')) ++i;
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  if (digits()) {
    if (i < n && s[i] == '.') {
      ++i;
      digits();
    }
  } else {
    if (i >= n || s[i] != '.') return false;
    ++i;
    if (!digits()) return false;
  }
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    if (!digits()) return false;
  }
  while (i < n && (s[i] == ' ' || s[i] == '\t')) ++i;
  return i == n;
}

// ---------------------------------------------------------------- Python's csv (strict)
// Lines as Python's text reader splits them with newline="": at \r\n, \r or \n, each with its
// terminator.
struct Lines {
  const std::string& text;
  std::size_t at = 0;
  long long count = 0;  // lines handed out (csv's line_num)
  bool next(std::string_view& line) {
    if (at >= text.size()) return false;
    std::size_t end = text.find_first_of("\r\n", at);
    if (end == std::string::npos) {
      end = text.size();
    } else {
      end += (text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') ? 2 : 1;
    }
    line = std::string_view(text).substr(at, end - at);
    at = end;
    ++count;
    return true;
  }
};

struct CsvError {
  std::string what;
};

// One record (csv.reader's next()); false at the end of the text.
bool next_record(Lines& lines, std::vector<std::string>& fields) {
  enum State { kStartRecord, kStartField, kInField, kInQuoted, kQuoteInQuoted, kEatCrnl };
  fields.clear();
  State state = kStartRecord;
  std::string field;
  auto save = [&] {
    fields.push_back(field);
    field.clear();
  };
  auto add = [&](char c) {
    if (field.size() >= L::kMaxLineBytes) {
      throw CsvError{"field larger than field limit (" + std::to_string(L::kMaxLineBytes) + ")"};
    }
    field += c;
  };
  std::string_view line;
  bool any = false;
  while (lines.next(line)) {
    any = true;
    for (std::size_t k = 0; k <= line.size(); ++k) {
      const bool eol = k == line.size();
      const char c = eol ? '\0' : line[k];
      switch (state) {
        case kStartRecord:
          if (eol) return true;  // an empty line: []
          if (c == '\n' || c == '\r') {
            state = kEatCrnl;
            break;
          }
          state = kStartField;
          [[fallthrough]];
        case kStartField:
          if (eol || c == '\n' || c == '\r') {
            save();
            state = eol ? kStartRecord : kEatCrnl;
          } else if (c == '"') {
            state = kInQuoted;
          } else if (c == ',') {
            save();
          } else {
            add(c);
            state = kInField;
          }
          break;
        case kInField:
          if (eol || c == '\n' || c == '\r') {
            save();
            state = eol ? kStartRecord : kEatCrnl;
          } else if (c == ',') {
            save();
            state = kStartField;
          } else {
            add(c);
          }
          break;
        case kInQuoted:
          if (eol) break;
          if (c == '"') {
            state = kQuoteInQuoted;
          } else {
            add(c);
          }
          break;
        case kQuoteInQuoted:
          if (!eol && c == '"') {
            add(c);
            state = kInQuoted;
          } else if (!eol && c == ',') {
            save();
            state = kStartField;
          } else if (eol || c == '\n' || c == '\r') {
            save();
            state = eol ? kStartRecord : kEatCrnl;
          } else {
            throw CsvError{"',' expected after '\"'"};
          }
          break;
        case kEatCrnl:
          if (eol) {
            state = kStartRecord;
          } else if (c != '\n' && c != '\r') {
            throw CsvError{"new-line character seen in unquoted field - do you need to open the "
                           "file with newline=''?"};
          }
          break;
      }
      if (eol && state == kStartRecord) return true;
    }
  }
  if (!any) return false;
  if (state != kStartRecord && state != kEatCrnl && (!field.empty() || state == kInQuoted)) {
    throw CsvError{"unexpected end of data"};
  }
  if (state == kStartField || state == kInField || state == kQuoteInQuoted) save();
  return true;
}

// The file's bytes, at most `limit`, as Python's gco.files.read_bounded reads them.
std::string read_bounded(const std::string& path, std::size_t limit, const char* what) {
  const std::string where = detail::shown_path(path);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENOENT) fail(where + ": no such file");
    fail(where + ": cannot read (OSError: " + std::strerror(e) + ")");
  }
  if (!S_ISREG(st.st_mode)) fail(where + ": not a regular file");
  if (static_cast<std::size_t>(st.st_size) > limit) {
    fail(where + ": " + std::to_string(st.st_size) + " bytes, more than the " + std::to_string(limit) +
         " a " + what + " may have");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(where + ": cannot read (OSError: " + std::strerror(errno) + ")");
  std::string data(static_cast<std::size_t>(st.st_size) + 1, '\0');
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  if (in.bad()) fail(where + ": cannot read (OSError: " + std::strerror(errno) + ")");
  data.resize(static_cast<std::size_t>(in.gcount()));
  if (data.size() > limit) fail(where + ": more than the " + std::to_string(limit) + " bytes a " + what + " may have");
  return data;
}

std::string name_problem(const std::string& name) {
  if (name.empty()) return "an empty name";
  std::size_t chars = 0;
  for (unsigned char c : name) chars += (c & 0xC0) != 0x80;
  if (chars > L::kMaxName) {
    return "name " + short_repr(name) + " is longer than " + std::to_string(L::kMaxName) + " characters";
  }
  if (!detail::py_printable(name)) return "name " + short_repr(name) + " has unprintable characters";
  return "";
}

}  // namespace

void check_demonstration_rows(const std::string& where, const Eigen::VectorXd& t,
                              const Positions& p, const Quaternions& q, long long first_row,
                              const std::vector<long long>& lines) {
  const Eigen::Index n = t.size();
  auto row = [&](Eigen::Index i) {
    return std::to_string(lines.empty() ? first_row + i : lines[static_cast<std::size_t>(i)]);
  };
  if (n < 2) fail(where + ": at least 2 samples needed, got " + std::to_string(n));
  if (p.rows() != n || q.rows() != n) {
    fail(where + ": " + std::to_string(n) + " times, " + std::to_string(p.rows()) + " positions, " +
         std::to_string(q.rows()) + " orientations");
  }
  auto value = [&](Eigen::Index i, int j) { return j == 0 ? t[i] : j < 4 ? p(i, j - 1) : q(i, j - 4); };
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int j = 0; j < 8; ++j) {
      if (!std::isfinite(value(i, j))) {
        fail(where + ": row " + row(i) + ": column '" + kColumns[j] + "' is not finite (" +
             py_float(value(i, j)) + ")");
      }
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double limit = j == 0 ? L::kMaxTime : L::kMaxCoordinate;
      if (std::abs(value(i, j)) > limit) {
        fail(where + ": row " + row(i) + ": column '" + kColumns[j] + "' is out of range (" +
             py_g(value(i, j)) + "; |value| <= " + py_g(limit) + ")");
      }
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    // as numpy's norm: the squares summed in order
    const double s = ((q(i, 0) * q(i, 0) + q(i, 1) * q(i, 1)) + q(i, 2) * q(i, 2)) + q(i, 3) * q(i, 3);
    const double norm = std::sqrt(s);
    if (!(std::abs(norm - 1.0) <= L::kQuaternionTolerance)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.6f", norm);
      fail(where + ": row " + row(i) + ": quaternion norm " + buf + " is not 1");
    }
  }
  for (Eigen::Index i = 1; i < n; ++i) {
    if (!(t[i] - t[i - 1] > 0)) {
      fail(where + ": row " + row(i) + ": time " + py_float(t[i]) + " does not increase (previous " +
           py_float(t[i - 1]) + ")");
    }
  }
}

DemonstrationRecord parse_demonstration_csv(const std::string& bytes, const std::string& where) {
  // lines of more than kMaxLineBytes (split at \n, as Python's csv field limit counts)
  if (bytes.size() > L::kMaxLineBytes) {
    std::size_t start = 0;
    for (long long line = 1;; ++line) {
      const std::size_t end = std::min(bytes.find('\n', start), bytes.size());
      if (end - start > L::kMaxLineBytes) {
        fail(where + ": line " + std::to_string(line) + ": longer than " +
             std::to_string(L::kMaxLineBytes) + " bytes");
      }
      if (end >= bytes.size()) break;
      start = end + 1;
    }
  }
  const std::string bad = detail::utf8_problem(where, bytes);
  if (!bad.empty()) fail(bad);
  const std::string text = bytes.rfind("\xEF\xBB\xBF", 0) == 0 ? bytes.substr(3) : bytes;

  DemonstrationRecord out;
  Lines lines{text};
  long long skipped = 0;
  if (!text.empty() && text[0] == '#') {  // a `# frame: <link>` line
    std::string_view first;
    lines.next(first);
    lines.count = 0;
    const std::string body(first.substr(1));
    const std::size_t colon = body.find(':');
    const std::string key = strip(body.substr(0, colon));
    const std::string link = colon == std::string::npos ? "" : strip(body.substr(colon + 1));
    if (key != "frame" || colon == std::string::npos || !is_link(link)) {
      fail(where + ": line 1: " + short_repr(strip(body), 60) +
           " is not a frame line ('# frame: <link>', a link of the robot's URDF fixed to the tcp)");
    }
    out.frame = link;
    skipped = 1;
  }
  std::vector<std::string> fields, header;
  std::vector<double> values;
  std::vector<long long> rows;
  try {
    if (!next_record(lines, header)) {
      fail(where + ": empty file (expected header t,x,y,z,qx,qy,qz,qw)");
    }
    const long long header_line = skipped + lines.count;
    std::string joined;
    for (auto& h : header) {
      h = strip(h);
      joined += (joined.empty() && &h == &header.front() ? "" : ",") + h;
    }
    std::vector<std::string> missing, twice;
    std::size_t idx[8];
    for (int j = 0; j < 8; ++j) {
      const auto c = std::count(header.begin(), header.end(), kColumns[j]);
      if (c == 0) missing.emplace_back(kColumns[j]);
      if (c > 1) twice.emplace_back(kColumns[j]);
      idx[j] = static_cast<std::size_t>(std::find(header.begin(), header.end(), kColumns[j]) - header.begin());
    }
    auto list = [](const std::vector<std::string>& v) {
      std::string s;
      for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
      return s;
    };
    if (!missing.empty()) {
      fail(where + ": line " + std::to_string(header_line) + ": missing column(s) " + list(missing) +
           " (header: " + short_repr(joined, 80) + ")");
    }
    if (!twice.empty()) {
      fail(where + ": line " + std::to_string(header_line) + ": column(s) " + list(twice) +
           " appear more than once in the header");
    }
    const std::size_t width = header.size();
    while (next_record(lines, fields)) {
      const long long line = skipped + lines.count;
      if (fields.size() != width) {
        if (fields.empty() || (fields.size() == 1 && strip(fields[0]).empty())) continue;
        fail(where + ": row " + std::to_string(line) + ": " + std::to_string(fields.size()) +
             " fields, expected " + std::to_string(width));
      }
      rows.push_back(line);
      if (rows.size() > L::kMaxSamples) {
        fail(where + ": more than " + std::to_string(L::kMaxSamples) + " samples");
      }
      for (int j = 0; j < 8; ++j) {
        const std::string& s = fields[idx[j]];
        if (!is_decimal(s)) {
          const std::string v = strip(s, " \t\n\r\v\f");
          std::string lower;
          for (char ch : v.substr(v.find_first_not_of("+-") == std::string::npos ? v.size() : v.find_first_not_of("+-"))) {
            lower += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
          }
          const std::string what = v.empty() ? "is empty"
                                   : (lower == "nan" || lower == "inf" || lower == "infinity")
                                       ? "is not finite (" + short_repr(s) + ")"
                                       : "is not a number (" + short_repr(s) +
                                             "; a decimal literal such as -1.5e-3)";
          fail(where + ": row " + std::to_string(line) + ": column '" + kColumns[j] + "' " + what);
        }
        values.push_back(std::strtod(s.c_str(), nullptr));  // correctly rounded, as float()
      }
    }
  } catch (const CsvError& e) {
    fail(where + ": row " + std::to_string(skipped + lines.count) + ": not CSV (Error: " + e.what + ")");
  }
  if (rows.empty()) fail(where + ": no samples");
  const auto n = static_cast<Eigen::Index>(rows.size());
  Demonstration& d = out.demonstration;
  d.time.resize(n);
  d.positions.resize(n, 3);
  d.orientations.resize(n, 4);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double* v = values.data() + 8 * i;
    d.time[i] = v[0];
    d.positions.row(i) << v[1], v[2], v[3];
    d.orientations.row(i) << v[4], v[5], v[6], v[7];
  }
  check_demonstration_rows(where, d.time, d.positions, d.orientations, 2, rows);
  try {
    d.validate();
  } catch (const std::invalid_argument& e) {
    fail(where + ": " + e.what());
  }
  return out;
}

DemonstrationRecord load_demonstration_csv(const std::string& path) {
  DemonstrationRecord r = parse_demonstration_csv(
      read_bounded(path, L::kMaxCsvBytes, "demonstration CSV"), detail::shown_path(path));
  r.name = fs::path(path).stem().string();
  return r;
}

std::array<int, 2> bundle_csv_cell(const std::string& path) {
  const std::string where = detail::shown_path(path);
  const std::string name = fs::path(path).filename().string();
  static const std::regex pattern("^cell_([0-9]+)_([0-9]+)_.*\\.csv$");
  std::smatch m;
  if (name.find('\n') != std::string::npos || !std::regex_match(name, m, pattern)) {
    fail(where + ": a bundle's CSV is named cell_<row>_<col>_<name>.csv (the cell it demonstrates)");
  }
  const std::string problem = name_problem(fs::path(path).stem().string());
  if (!problem.empty()) fail(where + ": " + problem);
  std::array<int, 2> cell{};
  std::string shown[2];
  bool outside = false;
  for (int k = 0; k < 2; ++k) {
    const std::string g = m[k + 1].str();
    std::string digits = g.substr(std::min(g.find_first_not_of('0'), g.size()));
    if (digits.empty()) digits = "0";
    shown[k] = g.size() <= 24 ? g : g.substr(0, 24) + "...";
    if (digits.size() > 7 || std::stol(digits) >= L::kMaxCell) {
      outside = true;
    } else {
      cell[k] = static_cast<int>(std::stol(digits));
    }
  }
  if (outside) {
    fail(where + ": cell (" + shown[0] + ", " + shown[1] + ") is outside 0 <= row, col < " +
         std::to_string(L::kMaxCell));
  }
  return cell;
}

std::vector<std::string> bundle_csv_files(const std::string& directory) {
  std::vector<std::string> names;
  std::error_code ec;
  fs::directory_iterator it(directory, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() >= 4 && name.compare(name.size() - 4, 4, ".csv") == 0) names.push_back(name);
  }
  if (ec) fail(detail::shown_path(directory) + ": cannot list (OSError: " + ec.message() + ")");
  if (names.size() > L::kMaxDemos) {
    fail(detail::shown_path(directory) + ": " + std::to_string(names.size()) + " CSVs, more than " +
         std::to_string(L::kMaxDemos));
  }
  std::sort(names.begin(), names.end());
  std::vector<std::string> out;
  for (const std::string& name : names) {
    out.push_back((fs::path(directory) / name).string());
    bundle_csv_cell(out.back());
  }
  return out;
}

std::vector<DemonstrationRecord> load_demonstrations(const std::string& path) {
  const std::string where = detail::shown_path(path);
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return {load_demonstration_csv(path)};
  std::vector<DemonstrationRecord> out;
  std::size_t total = 0;
  for (const std::string& file : bundle_csv_files(path)) {
    out.push_back(load_demonstration_csv(file));
    out.back().cell = bundle_csv_cell(file);
    total += static_cast<std::size_t>(out.back().demonstration.size());
    if (total > L::kMaxSamples) {
      fail(where + ": more than " + std::to_string(L::kMaxSamples) + " samples in its CSVs");
    }
  }
  if (out.empty()) fail("no demonstrations in " + where + ": expected cell_R_C_*.csv files");
  return out;
}

}  // namespace gco
