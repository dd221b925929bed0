#pragma once
// Output that is never left half-written: each file is written under a temporary name in
// its own directory and renamed into place (atomic on POSIX file systems), so a run that
// fails or is killed leaves every file either complete or absent.
#include <functional>
#include <string>

namespace predmap_apps {

/// Calls write(tmp) to write a file at the temporary path tmp, then renames it to path.
/// On any failure tmp is removed and predmap::Error names path.
void writeAtomically(const std::string& path,
                     const std::function<void(const std::string& tmp)>& write);

/// Writes text to path atomically.
void writeTextAtomically(const std::string& path, const std::string& text);

}  // namespace predmap_apps
