#include "navgraph/base/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <ostream>

namespace navgraph::base {
namespace fs = std::filesystem;

std::string WriteFailure::message() const {
  switch (step) {
    case Step::kCreate:
      return "cannot create " + tmp.string();
    case Step::kWrite:
      return "cannot write " + tmp.string() + (detail.empty() ? "" : ": " + detail);
    case Step::kRename:
      break;
  }
  return "cannot rename " + tmp.string() + ": " + detail;
}

void SyncPath(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_DIRECTORY : 0) | O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;  // best effort: durability, not correctness, depends on it
  ::fsync(fd);
  ::close(fd);
}

namespace {

fs::path TemporaryOf(const fs::path& path, std::string_view suffix) {
  fs::path tmp = path;
  tmp += std::string(suffix);
  return tmp;
}

WriteFailure Failed(WriteFailure::Step step, const fs::path& tmp, std::string detail) {
  std::error_code ignored;
  fs::remove(tmp, ignored);
  return WriteFailure{step, tmp, std::move(detail)};
}

// The complete temporary replaces path.
std::optional<WriteFailure> Commit(const fs::path& tmp, const fs::path& path,
                                   const AtomicWriteOptions& options) {
  if (options.sync) SyncPath(tmp, /*directory=*/false);
  std::error_code error;
  fs::rename(tmp, path, error);
  if (error) return Failed(WriteFailure::Step::kRename, tmp, error.message());
  if (options.sync)
    SyncPath(path.has_parent_path() ? path.parent_path() : fs::path("."), /*directory=*/true);
  return std::nullopt;
}

}  // namespace

std::optional<WriteFailure> WriteFileAtomicallyByName(
    const fs::path& path, const std::function<std::string(const fs::path& tmp)>& write,
    const AtomicWriteOptions& options, std::string_view suffix) {
  const fs::path tmp = TemporaryOf(path, suffix);
  std::string problem;
  try {
    problem = write(tmp);
  } catch (const std::exception& e) {
    return Failed(WriteFailure::Step::kWrite, tmp, e.what());
  }
  if (!problem.empty()) return Failed(WriteFailure::Step::kWrite, tmp, problem);
  return Commit(tmp, path, options);
}

std::optional<WriteFailure> WriteFileAtomically(const fs::path& path,
                                                const std::function<void(std::ostream&)>& write,
                                                const AtomicWriteOptions& options) {
  const fs::path tmp = TemporaryOf(path, ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Failed(WriteFailure::Step::kCreate, tmp, "");
    try {
      write(out);
    } catch (const std::exception& e) {
      out.close();
      return Failed(WriteFailure::Step::kWrite, tmp, e.what());
    }
    out.close();
    if (!out) return Failed(WriteFailure::Step::kWrite, tmp, "");
  }
  return Commit(tmp, path, options);
}

std::optional<WriteFailure> WriteFileAtomically(const fs::path& path, std::string_view bytes,
                                                const AtomicWriteOptions& options) {
  return WriteFileAtomically(
      path, [bytes](std::ostream& out) { out.write(bytes.data(), std::ssize(bytes)); }, options);
}

}  // namespace navgraph::base
