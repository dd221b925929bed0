#pragma once
// The programs' input paths, checked without exceptions from std::filesystem: a path that
// is too long, unreadable or of the wrong kind is a predmap::Error naming the option.
#include <filesystem>
#include <string>
#include <vector>

namespace predmap_apps {

/// The .pcd entries of directory dir in name order (regular files or not: the loader rejects
/// what it cannot read, so a replay counts it). Throws predmap::Error naming `option` if dir
/// is not a readable directory or holds no .pcd entry.
std::vector<std::filesystem::path> pcdFilesIn(const std::string& dir, const std::string& option);

/// Whether path is a directory / a regular file; false for any error (too long, missing).
bool isDirectory(const std::string& path);
bool isRegularFile(const std::string& path);

}  // namespace predmap_apps
