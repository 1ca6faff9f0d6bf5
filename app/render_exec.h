// `cutpoint render` runs in its own executable, `cutpoint-render`, beside
// `cutpoint`: only it links VTK and the render backend, so every other
// command starts without loading them (the way git runs its subcommands).
#pragma once

namespace cutpoint::app {

// Replaces this process with `cutpoint-render` from this executable's folder,
// passing argv[2..]; its exit status becomes ours. Returns only on failure,
// after an `error:` line naming the missing executable; the status to exit with.
int execRenderCommand(int argc, char** argv);

}  // namespace cutpoint::app
