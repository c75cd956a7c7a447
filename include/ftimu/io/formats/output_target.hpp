// Where an output file's bytes go. Replacing a regular file by renaming a finished
// temporary file over it is atomic; done blindly, the same rename replaces a
// symlink by a regular file (its target keeps the old content) and a FIFO or a
// character device (/dev/stdout) by a regular file nobody reads.
#pragma once

#include <string>

namespace ftimu::io {

struct OutputTarget {
  std::string path;     // the file itself: `path` with its symlinks followed
  bool replace = true;  // a regular file or none yet: write `path.tmp.PID`, rename at the end
};

// Follows the symlinks of `path` (also a dangling one: the rename creates its
// target). Anything else that exists and is not a regular file (FIFO, character
// device, socket, directory), and a descriptor named through /proc (/dev/stdout,
// /dev/fd/N), is written in place, where the open reports what it cannot do.
// Errors other than "does not exist" are left to that open, too.
OutputTarget resolve_output(const std::string& path);

}  // namespace ftimu::io
