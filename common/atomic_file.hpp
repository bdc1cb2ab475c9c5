#pragma once
// Files that a reader never sees half-written: written to a temporary file beside the target
// (same file system), then renamed over it; and the reader of a whole file.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace dem {

// Runs `write(temporary_path)` and renames the temporary file to `path`; on any failure the
// temporary file is removed and std::runtime_error (naming `path`) is thrown. The temporary
// file is named path + ".tmp.<pid>.<n>".
void write_atomically(const std::string& path, const std::function<void(const std::string& temporary_path)>& write);

// `content` to `path`, atomically.
void write_file_atomically(const std::string& path, std::string_view content);

// Every byte of the file at `path`, or nothing when it cannot be opened or read.
std::optional<std::string> read_whole_file(const std::filesystem::path& path);

}  // namespace dem
