#pragma once

#include <string>
#include <vector>

namespace vantage {

/// Writes `contents` to `path` through a temporary file in the same directory and a rename,
/// so that readers never see a partial file and a failed run leaves nothing behind.
/// Throws InputError(path, ...) when the directory is not writable.
void WriteFileAtomically(const std::string& path, const std::string& contents);

/// Refuses to write `output_path` when it is one of `input_paths` (the same file, through
/// any path or link): writing it would destroy an input. Throws InputError(output_path, ...)
/// naming the input and `option` (the flag to change, e.g. "-o"). Empty paths are ignored.
void RefuseOutputOverInput(const std::string& output_path,
                           const std::vector<std::string>& input_paths, const std::string& option);

/// Refuses an output file whose folder does not exist (before any work is done, and so that
/// the message names the output, not a temporary file beside it). Throws
/// InputError(output_path, ...) naming the folder and `option`. An empty path is ignored.
void RefuseMissingOutputFolder(const std::string& output_path, const std::string& option);

/// Refuses an output folder that holds one of `input_paths` (at any depth), for outputs that
/// replace the whole folder. Throws InputError(output_dir, ...) naming the input and `option`.
void RefuseOutputDirHoldingInput(const std::string& output_dir,
                                 const std::vector<std::string>& input_paths,
                                 const std::string& option);

/// Reads a whole file. Throws InputError(path, ...) when it cannot be read, is a folder, or is
/// larger than 512 MB (every file read so is a JSON mission, scenario or config).
std::string ReadFileToString(const std::string& path);

}  // namespace vantage
