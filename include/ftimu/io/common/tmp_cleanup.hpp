// Temporary output files (CsvWriter's PATH.tmp.PID) removed when SIGTERM or
// SIGINT ends the process: the destructors that remove them do not run then.
// The paths are copied into fixed slots in advance, so the handler needs only
// unlink(), which is async-signal-safe.
#pragma once

#include <string>

namespace ftimu::io::tmp_cleanup {

// Registers `path`; returns its slot, or -1 when all slots are taken or the path
// is too long (that file is then left behind by a signal, as before).
int add(const std::string& path);
// Forgets a slot from add() (-1 is ignored).
void remove(int slot);
// SIGTERM and SIGINT: unlink every registered path, then die of the signal as
// if there were no handler (the exit status still says which signal).
void install_signal_handlers();

}  // namespace ftimu::io::tmp_cleanup
