#include "workers/artifact_store.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <openssl/evp.h>
#include <stdexcept>
#include <unistd.h>

namespace wb::workers {

std::string sha256_hex(const std::string &bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), md, &n, EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("sha256 failed");
  static const char *hex = "0123456789abcdef";
  std::string out;
  out.reserve(2 * n);
  for (unsigned int i = 0; i < n; ++i) {
    out.push_back(hex[md[i] >> 4]);
    out.push_back(hex[md[i] & 15]);
  }
  return out;
}

ArtifactStore::ArtifactStore(std::filesystem::path root, std::size_t inline_max_bytes)
    : root_(std::move(root)), inline_max_(inline_max_bytes) {
  std::filesystem::create_directories(root_);
}

namespace {
void fsync_path(const std::filesystem::path &p, int flags) {
  const int fd = ::open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0)
    throw std::runtime_error("open " + p.string() + ": " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0)
    throw std::runtime_error("fsync " + p.string() + ": " + std::strerror(errno));
}

void write_durably(const std::filesystem::path &path, const std::string &bytes) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error("create " + tmp.string() + ": " + std::strerror(errno));
  std::size_t off = 0;
  while (off < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + off, bytes.size() - off);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      throw std::runtime_error("write " + tmp.string() + ": " + std::strerror(e));
    }
    off += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  const int sync_errno = errno;
  const bool closed = ::close(fd) == 0;
  if (!synced || !closed) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("fsync " + tmp.string() + ": " +
                             std::strerror(synced ? errno : sync_errno));
  }
  std::filesystem::rename(tmp, path);
  fsync_path(path.parent_path(), O_RDONLY | O_DIRECTORY);
}
} // namespace

queue::ArtifactRecord ArtifactStore::put(std::int64_t run_id, int attempt, const std::string &name,
                                         const std::string &media_type,
                                         const std::string &bytes) const {
  queue::ArtifactRecord r;
  r.name = name;
  r.media_type = media_type;
  r.size = static_cast<std::int64_t>(bytes.size());
  r.sha256 = sha256_hex(bytes);
  if (bytes.size() <= inline_max_) {
    r.content = bytes;
    return r;
  }
  const std::string rel = std::to_string(run_id) + "/a" + std::to_string(attempt) + "/" + name;
  const std::filesystem::path path = root_ / rel;
  // <root>/<run>/a<attempt>/: every directory this creates is fsync'ed in its parent, so the
  // committed row never points into a directory that a power loss could take away
  const std::filesystem::path run_dir = root_ / std::to_string(run_id);
  const bool new_run_dir = !std::filesystem::exists(run_dir);
  const bool new_attempt_dir = !std::filesystem::exists(path.parent_path());
  std::filesystem::create_directories(path.parent_path());
  write_durably(path, bytes);
  if (new_attempt_dir)
    fsync_path(run_dir, O_RDONLY | O_DIRECTORY);
  if (new_run_dir)
    fsync_path(root_, O_RDONLY | O_DIRECTORY);
  r.file = rel;
  return r;
}

void ArtifactStore::remove_attempt(std::int64_t run_id, int attempt) const {
  std::error_code ec;
  std::filesystem::remove_all(root_ / std::to_string(run_id) / ("a" + std::to_string(attempt)), ec);
}

} // namespace wb::workers
