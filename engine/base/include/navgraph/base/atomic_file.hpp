#pragma once

// Files written whole or not at all: the bytes go to "<path>.tmp", which is renamed over
// `path` only once it is complete, so a reader — or a run stopped by a crash, a Ctrl-C or a
// full disk — never sees half a file, and a failed write leaves what was there before.
// Every writer of navgraph's outputs goes through here (maps, trajectories, grids, reports,
// traces, pictures).

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>

namespace navgraph::base {

struct AtomicWriteOptions {
  // fsync the file before the rename and its folder after it, for outputs that must survive
  // a power loss (a map, a grid) rather than only a crash.
  bool sync = false;
};

// What failed, the temporary file (already removed) and why.
struct WriteFailure {
  enum class Step { kCreate, kWrite, kRename };
  Step step = Step::kWrite;
  std::filesystem::path tmp;
  std::string detail;  // the writer's message, or the rename's error; may be empty

  // "cannot create <tmp>", "cannot write <tmp>[: detail]", "cannot rename <tmp>: detail".
  std::string message() const;
};

// `write` fills the stream of "<path>.tmp"; a stream left in a failed state, or an exception
// from `write`, is a failure (kWrite, the exception's what() as detail).
std::optional<WriteFailure> WriteFileAtomically(const std::filesystem::path& path,
                                                const std::function<void(std::ostream&)>& write,
                                                const AtomicWriteOptions& options = {});

std::optional<WriteFailure> WriteFileAtomically(const std::filesystem::path& path,
                                                std::string_view bytes,
                                                const AtomicWriteOptions& options = {});

// For writers that take a file name (PCL, OpenCV): `write(tmp)` creates the temporary
// and returns "" when it succeeded, else why it did not. `suffix` names the temporary
// "<path><suffix>" (OpenCV picks its encoder by the extension: ".tmp.png").
std::optional<WriteFailure> WriteFileAtomicallyByName(
    const std::filesystem::path& path,
    const std::function<std::string(const std::filesystem::path& tmp)>& write,
    const AtomicWriteOptions& options = {}, std::string_view suffix = ".tmp");

// Flushes a file, or a folder's entries, to stable storage; best effort.
void SyncPath(const std::filesystem::path& path, bool directory);

}  // namespace navgraph::base
