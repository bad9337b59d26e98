#pragma once
// Command lines for /bin/sh: the one word-quoting rule and the one PATH lookup (the Slurm scripts and
// their submission, the ffmpeg command lines, render::have_ffmpeg).
#include <string>
#include <vector>

namespace microbed::shell {

// A word for sh: as is when plainly safe (letters, digits and _./:=,+@%-), else in single quotes (a quote
// inside written '\'').
std::string quote(const std::string& word);
// The words quoted, joined by spaces.
std::string words(const std::vector<std::string>& ws);
// The path of the executable `prog` in the first PATH folder holding one (an empty entry is the current
// folder), or "" when there is none or PATH is unset.
std::string find_in_path(const std::string& prog);

}  // namespace microbed::shell
