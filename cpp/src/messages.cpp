// The loaders' message helpers: Python's way of showing values, so a message reads the same
// whichever language loaded the file.
#include "messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <utility>

namespace gco::detail {

std::string py_float(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  int p = 1;
  for (; p <= 17; ++p) {  // the shortest precision that reads back as v
    std::snprintf(buf, sizeof buf, "%.*e", p - 1, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s(buf);
  const bool negative = s[0] == '-';
  if (negative) s.erase(0, 1);
  const std::size_t e_at = s.find('e');
  const int exponent = std::atoi(s.c_str() + e_at + 1);
  std::string digits;
  for (std::size_t i = 0; i < e_at; ++i) {
    if (s[i] != '.') digits += s[i];
  }
  while (digits.size() > 1 && digits.back() == '0') digits.pop_back();
  const int n = static_cast<int>(digits.size());
  std::string out;
  if (exponent >= -4 && exponent < 16) {
    if (exponent >= 0) {
      if (n <= exponent + 1) {
        out = digits + std::string(exponent + 1 - n, '0') + ".0";
      } else {
        out = digits.substr(0, exponent + 1) + "." + digits.substr(exponent + 1);
      }
    } else {
      out = "0." + std::string(-exponent - 1, '0') + digits;
    }
  } else {
    out = digits.substr(0, 1);
    if (n > 1) out += "." + digits.substr(1);
    char e[16];
    std::snprintf(e, sizeof e, "e%c%02d", exponent < 0 ? '-' : '+', std::abs(exponent));
    out += e;
  }
  return negative ? "-" + out : out;
}

std::string py_g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

namespace {

// One code point of UTF-8 text at i (advancing i); U+FFFD for a bad sequence.
char32_t next_code_point(std::string_view s, std::size_t& i) {
  const auto b = static_cast<unsigned char>(s[i]);
  int len = b < 0x80 ? 1 : (b >> 5) == 6 ? 2 : (b >> 4) == 14 ? 3 : (b >> 3) == 30 ? 4 : 0;
  if (len == 0 || i + len > s.size()) {
    ++i;
    return 0xFFFD;
  }
  char32_t c = len == 1 ? b : b & (0x7F >> len);
  for (int k = 1; k < len; ++k) c = (c << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
  i += len;
  return c;
}

bool printable(char32_t c) {
  if (c < 0x20 || (c >= 0x7F && c <= 0xA0) || c == 0xAD) return false;
  if (c == 0x1680 || (c >= 0x2000 && c <= 0x200F) || (c >= 0x2028 && c <= 0x202F)) return false;
  if ((c >= 0x205F && c <= 0x206F) || c == 0x3000 || c == 0xFEFF) return false;
  if ((c >= 0xD800 && c <= 0xF8FF) || c >= 0xF0000 || c == 0xFFFD + 1 || c == 0xFFFE ||
      c == 0xFFFF)
    return false;
  return true;
}

}  // namespace

bool py_printable(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    if (!printable(next_code_point(s, i))) return false;
  }
  return true;
}

std::string py_str_repr(std::string_view s) {
  const bool has_single = s.find('\'') != std::string_view::npos;
  const bool has_double = s.find('"') != std::string_view::npos;
  const char quote = has_single && !has_double ? '"' : '\'';
  std::string out(1, quote);
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t start = i;
    const char32_t c = next_code_point(s, i);
    char buf[16];
    if (c == static_cast<char32_t>(quote) || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (!printable(c)) {
      std::snprintf(buf, sizeof buf, c < 0x100 ? "\\x%02x" : c < 0x10000 ? "\\u%04x" : "\\U%08x",
                    static_cast<unsigned>(c));
      out += buf;
    } else {
      out.append(s.substr(start, i - start));
    }
  }
  return out + quote;
}

std::string cut(const std::string& repr, std::size_t n) {
  if (repr.size() <= n) return repr;
  const std::size_t i = (n - 3) / 2, j = n - 3 - i;
  return repr.substr(0, i) + "..." + repr.substr(repr.size() - j);
}

std::string shown_path(const std::string& path) {
  return py_printable(path) ? path : py_str_repr(path);
}

namespace {

// difflib's find_longest_match without junk: the longest block a[i:i+k] == b[j:j+k] in the
// ranges, the earliest in a, then in b.
struct Match {
  std::size_t i, j, k;
};

Match longest_match(std::string_view a, std::string_view b, std::size_t alo, std::size_t ahi,
                    std::size_t blo, std::size_t bhi) {
  Match best{alo, blo, 0};
  std::map<std::size_t, std::size_t> j2len;
  for (std::size_t i = alo; i < ahi; ++i) {
    std::map<std::size_t, std::size_t> next;
    for (std::size_t j = blo; j < bhi; ++j) {
      if (b[j] != a[i]) continue;
      auto it = j > 0 ? j2len.find(j - 1) : j2len.end();
      const std::size_t k = (it == j2len.end() ? 0 : it->second) + 1;
      next[j] = k;
      if (k > best.k) best = {i + 1 - k, j + 1 - k, k};
    }
    j2len = std::move(next);
  }
  return best;
}

std::size_t matched(std::string_view a, std::string_view b, std::size_t alo, std::size_t ahi,
                    std::size_t blo, std::size_t bhi) {
  const Match m = longest_match(a, b, alo, ahi, blo, bhi);
  if (m.k == 0) return 0;
  std::size_t total = m.k;
  if (alo < m.i && blo < m.j) total += matched(a, b, alo, m.i, blo, m.j);
  if (m.i + m.k < ahi && m.j + m.k < bhi) total += matched(a, b, m.i + m.k, ahi, m.j + m.k, bhi);
  return total;
}

}  // namespace

double sequence_ratio(std::string_view a, std::string_view b) {
  const std::size_t length = a.size() + b.size();
  if (length == 0) return 1.0;
  return 2.0 * static_cast<double>(matched(a, b, 0, a.size(), 0, b.size())) /
         static_cast<double>(length);
}

std::optional<std::string> close_match(std::string_view word,
                                       const std::vector<std::string>& candidates,
                                       double cutoff) {
  // get_close_matches: SequenceMatcher(seq1 = candidate, seq2 = word); the best score wins,
  // a tie goes to the larger string (heapq.nlargest of (score, x)).
  std::optional<std::pair<double, std::string>> best;
  for (const std::string& x : candidates) {
    const double r = sequence_ratio(x, word);
    if (r >= cutoff && (!best || std::make_pair(r, x) > *best)) best = std::make_pair(r, x);
  }
  if (!best) return std::nullopt;
  return best->second;
}

std::size_t utf8_error(std::string_view d) {
  const std::size_t n = d.size();
  for (std::size_t i = 0; i < n;) {
    const auto b = static_cast<unsigned char>(d[i]);
    if (b < 0x80) {
      ++i;
      continue;
    }
    auto at = [&](std::size_t k) { return i + k < n ? static_cast<unsigned char>(d[i + k]) : 0; };
    auto cont = [](unsigned char c) { return (c & 0xC0) == 0x80; };
    std::size_t len = 0;
    if (b >= 0xC2 && b <= 0xDF) {
      len = cont(at(1)) ? 2 : 0;
    } else if (b >= 0xE0 && b <= 0xEF) {
      const unsigned char lo = b == 0xE0 ? 0xA0 : 0x80, hi = b == 0xED ? 0x9F : 0xBF;
      len = at(1) >= lo && at(1) <= hi && cont(at(2)) ? 3 : 0;
    } else if (b >= 0xF0 && b <= 0xF4) {
      const unsigned char lo = b == 0xF0 ? 0x90 : 0x80, hi = b == 0xF4 ? 0x8F : 0xBF;
      len = at(1) >= lo && at(1) <= hi && cont(at(2)) && cont(at(3)) ? 4 : 0;
    }
    if (len == 0) return i;
    i += len;
  }
  return std::string_view::npos;
}

std::string utf8_problem(const std::string& where, std::string_view data) {
  const std::size_t bad = utf8_error(data);
  if (bad == std::string_view::npos) return "";
  const auto line = std::count(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(bad), '\n') + 1;
  char buf[64];
  std::snprintf(buf, sizeof buf, "not UTF-8 (byte 0x%02x at offset %zu)",
                static_cast<unsigned>(static_cast<unsigned char>(data[bad])), bad);
  return where + ": line " + std::to_string(line) + ": " + buf;
}

std::string one_line(std::string_view text) {
  if (py_printable(text)) return std::string(text);
  std::string out;
  bool space = false;
  for (char c : text) {
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '\v' || c == '\f') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

}  // namespace gco::detail
