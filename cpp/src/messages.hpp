#pragma once
// Private: what the file loaders (worksite_file.cpp, demonstration_files.cpp) share to write a
// one-line message the way the Python package always wrote them: values shown as Python's repr
// (shortened as reprlib does), numbers as Python formats them, the nearest valid key as
// difflib.get_close_matches finds it, and the first byte that is not UTF-8.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gco::detail {

/// Python's repr(float): the shortest digits that round-trip, '1e-07', '2.8', '1e+300', 'inf'.
std::string py_float(double v);

/// Python's format(v, 'g') (also C's %g).
std::string py_g(double v);

/// Python's repr(str) of UTF-8 text: quoted, escapes for what is not printable.
std::string py_str_repr(std::string_view s);

/// reprlib's cut of a repr longer than `n` characters: head, '...', tail.
std::string cut(const std::string& repr, std::size_t n = 40);

/// True when every character of UTF-8 `s` is printable in Python's sense (no control, format,
/// separator other than the space, or unassigned-private code points, approximately).
bool py_printable(std::string_view s);

/// A path for a message: itself, or its repr when it holds unprintable characters.
std::string shown_path(const std::string& path);

/// difflib.SequenceMatcher(None, a, b).ratio() (no junk heuristic: keys are short).
double sequence_ratio(std::string_view a, std::string_view b);

/// difflib.get_close_matches(word, candidates, n=1, cutoff)[0], if any.
std::optional<std::string> close_match(std::string_view word,
                                       const std::vector<std::string>& candidates,
                                       double cutoff = 0.6);

/// The offset of the first byte of `data` that does not start a valid UTF-8 sequence (as
/// Python's decoder reports it), or npos.
std::size_t utf8_error(std::string_view data);

/// "<where>: line <n>: not UTF-8 (byte 0x.. at offset k)" for the first bad byte, or "".
std::string utf8_problem(const std::string& where, std::string_view data);

/// Text made one line: runs of whitespace (newlines included) as one space.
std::string one_line(std::string_view text);

}  // namespace gco::detail
