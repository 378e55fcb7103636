// Path pieces, as plain strings: no normalisation, no file system access.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace boxwood {

// The folder a path names a file in: "a/b.json" → "a", "b.json" → ".",
// "/b" → "/".
std::string folder_of(const std::string& path);
// The last component: "a/b.json" → "b.json".
std::string base_of(const std::string& path);
// `name` read relative to `folder`, unless it is absolute.
std::string path_in(const std::string& folder, const std::string& name);

// Splits at every `sep`: "a,,b" → {"a", "", "b"}, "" → {""}.
std::vector<std::string> split(std::string_view text, char sep);

}  // namespace boxwood
