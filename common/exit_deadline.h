#pragma once

#include <chrono>

namespace flotilla {

// Ends the process with `code` if it is still running `after` from now. Call it once the
// process's own work is done (its data sent or counted, its files written): what is left
// is tearing down DDS, which can hang for good (Cyclone joins a receive thread that is
// never woken when the process's interface vanished), and a stopped process must end in
// bounded time whatever the network does.
void ExitIfStillRunningAfter(std::chrono::milliseconds after, int code);

}  // namespace flotilla
