#pragma once
// Output files are written whole or not at all: to a temporary file beside the target, then
// renamed over it.
#include <string>

namespace ofbtune {

/// Writes `contents` to `path` atomically (temp file + rename). Throws InputError naming the path
/// if it cannot be written.
void WriteFileAtomically(const std::string& path, const std::string& contents);

/// Throws InputError if `path` could not be created or replaced (its directory is missing or not
/// writable). Used to check output paths before a long job starts; leaves no file behind.
void CheckWritable(const std::string& path);

/// Reads a whole file; throws InputError naming the path if it cannot be read.
std::string ReadFile(const std::string& path);

}  // namespace ofbtune
