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

/// The time stamps in the files' names, seconds after the first file's, when every name
/// holds one (PCL's OpenNI grabber writes `frame_20121214T142255.814212.pcd`: an ISO date
/// and time of day, fractions of a second optional) and they increase strictly; else empty
/// (the caller falls back to a frame rate).
std::vector<double> stampsFromFileNames(const std::vector<std::filesystem::path>& files);

/// Whether path is a directory / a regular file; false for any error (too long, missing).
bool isDirectory(const std::string& path);
bool isRegularFile(const std::string& path);

}  // namespace predmap_apps
