#include "volume/reader_process.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <condition_variable>
#include <csignal>
#include <mutex>
#include <thread>
#include <cstring>
#include <filesystem>
#include <string_view>

extern char** environ;

namespace vol {

using ibr::Status;
using ibr::StatusCode;

namespace {

constexpr std::string_view kChildFlag = "--ibrac-volume-reader";
constexpr int kResultFd = 3;

// ---- the child's side: results as native bytes (same program, same machine) --------------

bool WriteAll(int fd, const void* data, size_t n) {
  const auto* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k, n -= static_cast<size_t>(k);
  }
  return true;
}
template <typename T>
bool Put(int fd, const T& v) { return WriteAll(fd, &v, sizeof v); }
bool PutString(int fd, const std::string& s) {
  return Put(fd, static_cast<uint32_t>(s.size())) && WriteAll(fd, s.data(), s.size());
}
bool PutError(int fd, const Status& s) {
  return Put(fd, uint8_t{0}) && Put(fd, static_cast<uint8_t>(s.code())) && PutString(fd, s.message());
}

bool PutVolume(int fd, const Volume& v) {
  const VolumeGeometry& g = v.geometry();
  double numbers[15] = {g.spacing.x, g.spacing.y, g.spacing.z, g.origin.x, g.origin.y, g.origin.z};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) numbers[6 + 3 * r + c] = g.direction.m[r][c];
  return Put(fd, uint8_t{1}) && Put(fd, static_cast<uint8_t>(v.type())) && Put(fd, g.dims) &&
         WriteAll(fd, numbers, sizeof numbers) && WriteAll(fd, v.raw(), v.ByteSize());
}

template <typename T>
bool PutVector(int fd, const std::vector<T>& v) {
  return Put(fd, static_cast<uint64_t>(v.size())) && WriteAll(fd, v.data(), v.size() * sizeof(T));
}
bool PutMesh(int fd, const SurfaceMesh& m) {
  return Put(fd, uint8_t{1}) && PutString(fd, m.name) && PutVector(fd, m.vertices) &&
         PutVector(fd, m.normals) && PutVector(fd, m.triangles) && Put(fd, m.colour) &&
         Put(fd, m.opacity);
}

bool PutSeries(int fd, const std::vector<DicomSeriesInfo>& list) {
  if (!Put(fd, uint8_t{1}) || !Put(fd, static_cast<uint32_t>(list.size()))) return false;
  for (const DicomSeriesInfo& s : list)
    if (!PutString(fd, s.uid) || !Put(fd, static_cast<uint64_t>(s.fileCount)) ||
        !PutString(fd, s.description))
      return false;
  return true;
}

// ---- the parent's side -----------------------------------------------------------------

struct Child {
  pid_t pid = -1;
  int fd = -1;  // the read end of the result pipe
};

// Kills the child when it has not answered within the timeout (a reader that hangs on hostile
// bytes). Stopped before the child is reaped, so it never signals a recycled pid.
class Watchdog {
 public:
  Watchdog(pid_t pid, double seconds)
      : thread_([this, pid, seconds] {
          std::unique_lock lock(mutex_);
          if (!done_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return stop_; })) {
            fired_ = true;
            ::kill(pid, SIGKILL);
          }
        }) {}
  // Stops watching; whether the child was killed for taking too long.
  bool Stop() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    done_.notify_one();
    if (thread_.joinable()) thread_.join();
    return fired_;
  }
  ~Watchdog() { Stop(); }

 private:
  std::mutex mutex_;
  std::condition_variable done_;
  bool stop_ = false, fired_ = false;
  std::thread thread_;
};

ibr::StatusOr<Child> Spawn(const std::string& helper, std::vector<std::string> args) {
  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) return Status(StatusCode::kIoError, "cannot make a pipe");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, p[1], kResultFd);  // dup2 clears close-on-exec
  args.insert(args.begin(), {helper, std::string(kChildFlag)});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  Child c;
  const int rc = posix_spawn(&c.pid, helper.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(p[1]);
  if (rc != 0) {
    ::close(p[0]);
    return Status(StatusCode::kInternal, "cannot start the volume reader " + helper + ": " +
                                             std::strerror(rc));
  }
  c.fd = p[0];
  return c;
}

bool ReadAll(int fd, void* data, size_t n) {
  auto* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t k = ::read(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k, n -= static_cast<size_t>(k);
  }
  return true;
}
template <typename T>
bool Get(int fd, T* v) { return ReadAll(fd, v, sizeof *v); }
bool GetString(int fd, std::string* s) {
  uint32_t n = 0;
  if (!Get(fd, &n) || n > (1u << 20)) return false;
  s->resize(n);
  return ReadAll(fd, s->data(), n);
}

// Waits for the child; a timeout, a death by signal or a failed exchange becomes the one-line
// error.
Status Finish(const Child& c, Watchdog* watchdog, double timeoutSeconds, const std::string& path,
              bool exchanged) {
  ::close(c.fd);
  const bool late = watchdog->Stop();
  int status = 0;
  while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (late)
    return Status(StatusCode::kCorrupt, path + ": the reader took longer than " +
                                            std::to_string(static_cast<int>(timeoutSeconds)) +
                                            " s on this file and was stopped; the file is refused");
  if (WIFSIGNALED(status))
    return Status(StatusCode::kCorrupt,
                  path + ": the reader crashed on this file (" + strsignal(WTERMSIG(status)) +
                      " in a library reading it); the file is refused");
  if (!exchanged || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return Status(StatusCode::kInternal, path + ": the volume reader failed");
  return Status::Ok();
}

// The child's error message, when it sent one; true when the answer is a result.
bool ReadHeader(int fd, Status* error, bool* exchanged) {
  uint8_t ok = 0;
  if (!Get(fd, &ok)) {
    *exchanged = false;
    return false;
  }
  if (ok == 1) return true;
  uint8_t code = 0;
  std::string message;
  *exchanged = Get(fd, &code) && GetString(fd, &message);
  *error = Status(static_cast<StatusCode>(code), message);
  return false;
}

ibr::StatusOr<Volume> ReadVolume(int fd) {
  uint8_t type = 0;
  VolumeGeometry g;
  double numbers[15];
  if (!Get(fd, &type) || type > static_cast<uint8_t>(ScalarType::kFloat32) || !Get(fd, &g.dims) ||
      !ReadAll(fd, numbers, sizeof numbers))
    return Status(StatusCode::kInternal, "short answer");
  g.spacing = {numbers[0], numbers[1], numbers[2]};
  g.origin = {numbers[3], numbers[4], numbers[5]};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) g.direction.m[r][c] = numbers[6 + 3 * r + c];
  auto v = Volume::Allocate(g, static_cast<ScalarType>(type));
  if (!v.ok()) return v.status();
  if (!ReadAll(fd, v->raw(), v->ByteSize())) return Status(StatusCode::kInternal, "short answer");
  v->UpdateRange();
  return v;
}

template <typename T>
bool GetVector(int fd, std::vector<T>* v) {
  uint64_t n = 0;
  if (!Get(fd, &n) || n > (uint64_t{1} << 28)) return false;
  v->resize(static_cast<size_t>(n));
  return ReadAll(fd, v->data(), v->size() * sizeof(T));
}
ibr::StatusOr<SurfaceMesh> ReadMesh(int fd) {
  SurfaceMesh m;
  if (!GetString(fd, &m.name) || !GetVector(fd, &m.vertices) || !GetVector(fd, &m.normals) ||
      !GetVector(fd, &m.triangles) || !Get(fd, &m.colour) || !Get(fd, &m.opacity))
    return Status(StatusCode::kInternal, "short answer");
  IBR_RETURN_IF_ERROR(ValidateSurface(m));  // what the child sent is checked again
  return m;
}

}  // namespace

std::string ThisProgram() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : p.string();
}

std::string ReaderProgram() {
  const std::filesystem::path self = ThisProgram();
  const std::filesystem::path reader = self.parent_path() / "ibrac-reader";
  if (::access(reader.c_str(), X_OK) == 0) return reader.string();
  return self.string();
}

double ReaderTimeoutSeconds(const std::string& path) {
  std::error_code ec;
  uint64_t bytes = 0;
  if (std::filesystem::is_directory(path, ec)) {
    size_t seen = 0;
    for (auto it = std::filesystem::recursive_directory_iterator(
             path, std::filesystem::directory_options::skip_permission_denied, ec);
         !ec && it != std::filesystem::recursive_directory_iterator() && seen < 1000000;
         it.increment(ec), ++seen)
      if (it->is_regular_file(ec)) bytes += it->file_size(ec);
  } else {
    bytes = std::filesystem::file_size(path, ec);
    if (ec) bytes = 0;
  }
  return std::min(3600.0, 30.0 + static_cast<double>(bytes) / (4 << 20));
}

namespace {
// Asks the child (`args`) for a result `read` takes from its pipe; the child's error, a timeout
// or a crash becomes the one-line error naming `path`.
template <typename T, typename ReadFn>
ibr::StatusOr<T> AskChild(const std::string& helper, std::vector<std::string> args,
                          double timeoutSeconds, const std::string& path, ReadFn read) {
  auto child = Spawn(helper, std::move(args));
  if (!child.ok()) return child.status();
  Watchdog watchdog(child->pid, timeoutSeconds);
  Status error = Status::Ok();
  bool exchanged = true;
  ibr::StatusOr<T> result = Status(StatusCode::kInternal, "no answer");
  if (ReadHeader(child->fd, &error, &exchanged)) {
    result = read(child->fd);
    exchanged = result.ok();
  }
  Status ended = Finish(*child, &watchdog, timeoutSeconds, path, exchanged);
  if (!ended.ok()) return ended;
  if (!error.ok()) return error;
  return result;
}

ibr::StatusOr<std::vector<DicomSeriesInfo>> ReadSeries(int fd) {
  uint32_t n = 0;
  if (!Get(fd, &n) || n >= (1u << 20)) return Status(StatusCode::kInternal, "short answer");
  std::vector<DicomSeriesInfo> list;
  for (uint32_t i = 0; i < n; ++i) {
    DicomSeriesInfo s;
    uint64_t files = 0;
    if (!GetString(fd, &s.uid) || !Get(fd, &files) || !GetString(fd, &s.description))
      return Status(StatusCode::kInternal, "short answer");
    s.fileCount = files;
    list.push_back(std::move(s));
  }
  return list;
}
}  // namespace

ibr::StatusOr<Volume> LoadVolumeInChild(const std::string& helper, const std::string& path,
                                        const LoadOptions& options) {
  const double timeout =
      options.readerTimeoutSeconds > 0 ? options.readerTimeoutSeconds : ReaderTimeoutSeconds(path);
  return AskChild<Volume>(helper,
                          {"load", path, options.seriesUid, std::to_string(options.maxBytes)},
                          timeout, path, ReadVolume);
}

ibr::StatusOr<SurfaceMesh> LoadSurfaceMeshInChild(const std::string& helper,
                                                  const std::string& path) {
  return AskChild<SurfaceMesh>(helper, {"mesh", path}, ReaderTimeoutSeconds(path), path, ReadMesh);
}

ibr::StatusOr<std::vector<DicomSeriesInfo>> ListDicomSeriesInChild(const std::string& helper,
                                                                   const std::string& folder,
                                                                   double timeoutSeconds) {
  if (timeoutSeconds <= 0) timeoutSeconds = ReaderTimeoutSeconds(folder);
  return AskChild<std::vector<DicomSeriesInfo>>(helper, {"list", folder}, timeoutSeconds, folder,
                                                ReadSeries);
}

std::optional<int> RunVolumeReaderChild(int argc, char** argv) {
  if (argc < 2 || argv[1] != kChildFlag) return std::nullopt;
  const std::string_view what = argc > 2 ? argv[2] : "";
  bool sent = false;
  if (what == "load" && argc == 6) {
    LoadOptions o;
    o.seriesUid = argv[4];
    o.maxBytes = std::stoull(argv[5]);
    auto v = LoadVolume(argv[3], o);
    sent = v.ok() ? PutVolume(kResultFd, *v) : PutError(kResultFd, v.status());
  } else if (what == "mesh" && argc == 4) {
    auto m = LoadSurfaceMesh(argv[3]);
    sent = m.ok() ? PutMesh(kResultFd, *m) : PutError(kResultFd, m.status());
  } else if (what == "list" && argc == 4) {
    auto l = ListDicomSeries(argv[3]);
    sent = l.ok() ? PutSeries(kResultFd, *l) : PutError(kResultFd, l.status());
  }
  return sent ? 0 : 2;
}

}  // namespace vol
