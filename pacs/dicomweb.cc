#include "pacs/dicomweb.h"

#include <curl/curl.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <mutex>

#include <nlohmann/json.hpp>

namespace pacs {

using ibr::Status;
using ibr::StatusCode;
using nlohmann::json;

namespace {

constexpr size_t kMaxListBytes = 64u << 20;  // a QIDO-RS answer
constexpr size_t kMaxSeriesBytes = size_t{16} << 30;

bool IsUid(const std::string& s) {
  return !s.empty() && s.size() <= 64 &&
         std::all_of(s.begin(), s.end(), [](char c) { return c == '.' || (c >= '0' && c <= '9'); });
}

struct Sink {
  std::string* out;
  std::FILE* file;  // or this
  size_t limit;
  size_t bytes = 0;
  bool overflow = false, failed = false;
};

size_t Write(char* data, size_t size, size_t n, void* user) {
  auto* sink = static_cast<Sink*>(user);
  if (sink->bytes + size * n > sink->limit) {
    sink->overflow = true;
    return 0;  // curl stops with CURLE_WRITE_ERROR
  }
  sink->bytes += size * n;
  if (!sink->file) {
    sink->out->append(data, size * n);
  } else if (std::fwrite(data, 1, size * n, sink->file) != size * n) {
    sink->failed = true;
    return 0;
  }
  return size * n;
}

// A file's bytes, mapped read-only (the page cache holds them, not the heap).
class Mapped {
 public:
  explicit Mapped(const std::string& path) {
    const int fd = open(path.c_str(), O_RDONLY);
    struct stat st;
    if (fd >= 0 && fstat(fd, &st) == 0 && st.st_size > 0) {
      void* p = mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
      if (p != MAP_FAILED) data_ = {static_cast<const char*>(p), static_cast<size_t>(st.st_size)};
    }
    if (fd >= 0) close(fd);
  }
  ~Mapped() {
    if (!data_.empty()) munmap(const_cast<char*>(data_.data()), data_.size());
  }
  std::string_view bytes() const { return data_; }

 private:
  std::string_view data_;
};

// A DICOM JSON attribute's first value as text ("" when absent); a person name's alphabetic
// form; several values joined by backslashes, as DICOM writes them.
std::string Text(const json& dataset, const char* tag) {
  auto it = dataset.find(tag);
  if (it == dataset.end() || !it->is_object() || !it->contains("Value")) return "";
  std::string out;
  for (const json& v : (*it)["Value"]) {
    std::string one;
    if (v.is_string())
      one = v.get<std::string>();
    else if (v.is_number_integer())
      one = std::to_string(v.get<long long>());
    else if (v.is_object() && v.contains("Alphabetic") && v["Alphabetic"].is_string())
      one = v["Alphabetic"].get<std::string>();
    out += (out.empty() ? "" : "\\") + one;
  }
  return out;
}

uint32_t Count(const json& dataset, const char* tag) {
  const std::string t = Text(dataset, tag);
  char* end = nullptr;
  const unsigned long v = std::strtoul(t.c_str(), &end, 10);
  return end && *end == 0 && v < 0xffffffffu ? static_cast<uint32_t>(v) : 0;
}

ibr::StatusOr<json> ParseArray(const std::string& body, const std::string& what) {
  try {
    json j = body.empty() ? json::array() : json::parse(body);  // 204: nothing found
    if (!j.is_array()) return Status(StatusCode::kCorrupt, what + ": not a JSON array");
    for (const json& e : j)
      if (!e.is_object()) return Status(StatusCode::kCorrupt, what + ": not DICOM JSON");
    return j;
  } catch (const json::exception&) {
    return Status(StatusCode::kCorrupt, what + ": malformed JSON");
  }
}

}  // namespace

ibr::StatusOr<std::unique_ptr<DicomWebClient>> DicomWebClient::Create(const PacsOptions& o) {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
  if (o.url.rfind("http://", 0) != 0 && o.url.rfind("https://", 0) != 0)
    return Status(StatusCode::kInvalidArgument, "--pacs must be an http:// or https:// URL");
  auto c = std::unique_ptr<DicomWebClient>(new DicomWebClient());
  c->options_ = o;
  while (!c->options_.url.empty() && c->options_.url.back() == '/') c->options_.url.pop_back();
  if (!o.passwordFile.empty()) {
    std::ifstream f(o.passwordFile);
    if (!f || !std::getline(f, c->password_))
      return Status(StatusCode::kIoError, "cannot read the PACS password from " + o.passwordFile);
  }
  return c;
}

DicomWebClient::~DicomWebClient() = default;

Status DicomWebClient::Get(const std::string& path, const std::string& accept, std::string* out,
                           std::string* type, const std::string& file) {
  std::unique_ptr<CURL, void (*)(CURL*)> curl(curl_easy_init(), curl_easy_cleanup);
  if (!curl) return Status(StatusCode::kInternal, "curl_easy_init failed");
  CURL* h = curl.get();
  const std::string url = options_.url + path;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> to(
      file.empty() ? nullptr : std::fopen(file.c_str(), "wb"), std::fclose);
  if (!file.empty() && !to) return Status(StatusCode::kIoError, "cannot create " + file);
  Sink sink{out, to.get(), file.empty() ? kMaxListBytes : kMaxSeriesBytes};
  curl_slist* headers = curl_slist_append(nullptr, ("Accept: " + accept).c_str());
  std::unique_ptr<curl_slist, void (*)(curl_slist*)> keep(headers, curl_slist_free_all);
  curl_easy_setopt(h, CURLOPT_URL, url.c_str());
  curl_easy_setopt(h, CURLOPT_HTTPHEADER, headers);
  curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, Write);
  curl_easy_setopt(h, CURLOPT_WRITEDATA, &sink);
  curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(h, CURLOPT_TIMEOUT, static_cast<long>(options_.timeoutSeconds));
  curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT, 20L);
  curl_easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http,https");
  if (!options_.user.empty()) {
    curl_easy_setopt(h, CURLOPT_HTTPAUTH, CURLAUTH_BASIC);
    curl_easy_setopt(h, CURLOPT_USERNAME, options_.user.c_str());
    curl_easy_setopt(h, CURLOPT_PASSWORD, password_.c_str());
  }
  if (!options_.caFile.empty()) curl_easy_setopt(h, CURLOPT_CAINFO, options_.caFile.c_str());
  const CURLcode rc = curl_easy_perform(h);
  if (sink.overflow) return Status(StatusCode::kTooLarge, "PACS answer too large for " + path);
  if (sink.failed || (to && std::fflush(to.get()) != 0))
    return Status(StatusCode::kIoError, "cannot write " + file + ": " + std::strerror(errno));
  if (rc != CURLE_OK)
    return Status(StatusCode::kIoError, "PACS " + options_.url + ": " + curl_easy_strerror(rc));
  long code = 0;
  curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &code);
  if (code == 401 || code == 403)
    return Status(StatusCode::kIoError, "PACS " + options_.url + " refused the credentials (HTTP " +
                                            std::to_string(code) + ")");
  if (code != 200 && code != 204)
    return Status(StatusCode::kIoError,
                  "PACS " + options_.url + path + ": HTTP " + std::to_string(code));
  char* ct = nullptr;
  curl_easy_getinfo(h, CURLINFO_CONTENT_TYPE, &ct);
  if (type) *type = ct ? ct : "";
  return Status::Ok();
}

ibr::StatusOr<std::vector<codec::StudyEntry>> DicomWebClient::ListStudies() {
  std::string body;
  IBR_RETURN_IF_ERROR(Get("/studies?includefield=00081030&includefield=00080061",
                          "application/dicom+json", &body, nullptr));
  auto studies = ParseArray(body, "QIDO-RS studies");
  if (!studies.ok()) return studies.status();
  std::vector<codec::StudyEntry> out;
  for (const json& s : *studies) {
    codec::StudyEntry e;
    e.uid = Text(s, "0020000D");
    if (!IsUid(e.uid)) continue;  // nothing we could ask for
    e.patientName = Text(s, "00100010");
    e.patientId = Text(s, "00100020");
    e.studyDate = Text(s, "00080020");
    e.description = Text(s, "00081030");
    e.modalities = Text(s, "00080061");
    body.clear();
    IBR_RETURN_IF_ERROR(
        Get("/studies/" + e.uid + "/series?includefield=0008103E&includefield=00201209",
            "application/dicom+json", &body, nullptr));
    auto series = ParseArray(body, "QIDO-RS series");
    if (!series.ok()) return series.status();
    for (const json& r : *series) {
      codec::SeriesEntry se;
      se.uid = Text(r, "0020000E");
      if (!IsUid(se.uid)) continue;
      se.modality = Text(r, "00080060");
      se.description = Text(r, "0008103E");
      se.instances = Count(r, "00201209");
      e.series.push_back(std::move(se));
    }
    out.push_back(std::move(e));
  }
  return out;
}

ibr::StatusOr<std::string> DicomWebClient::StudyOfSeries(const std::string& series) {
  if (!IsUid(series)) return Status(StatusCode::kInvalidArgument, "not a DICOM UID: " + series);
  std::string body;
  IBR_RETURN_IF_ERROR(Get("/series?SeriesInstanceUID=" + series + "&includefield=0020000D",
                          "application/dicom+json", &body, nullptr));
  auto found = ParseArray(body, "QIDO-RS series");
  if (!found.ok()) return found.status();
  for (const json& r : *found)
    if (Text(r, "0020000E") == series && IsUid(Text(r, "0020000D"))) return Text(r, "0020000D");
  return Status(StatusCode::kNotFound, "the PACS has no series " + series);
}

ibr::StatusOr<size_t> DicomWebClient::RetrieveSeries(const std::string& study,
                                                     const std::string& series,
                                                     const std::string& folder) {
  if (!IsUid(study) || !IsUid(series))
    return Status(StatusCode::kInvalidArgument, "not a DICOM UID: " + study + " / " + series);
  // The body goes to a file beside the parts, mapped to split it, then deleted.
  const std::string response = folder + "/response.multipart";
  std::string type;
  IBR_RETURN_IF_ERROR(Get("/studies/" + study + "/series/" + series,
                          "multipart/related; type=\"application/dicom\"", nullptr, &type,
                          response));
  const Mapped body(response);
  auto parts = SplitMultipart(body.bytes(), type);
  if (!parts.ok()) return parts.status();
  if (parts->empty()) return Status(StatusCode::kNotFound, "PACS has no instance of series " + series);
  for (size_t i = 0; i < parts->size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/%05zu.dcm", i);
    std::ofstream f(folder + name, std::ios::binary);
    f.write((*parts)[i].data(), static_cast<std::streamsize>((*parts)[i].size()));
    f.close();
    if (!f) return Status(StatusCode::kIoError, "cannot write " + folder + name);
  }
  std::remove(response.c_str());
  return parts->size();
}

ibr::StatusOr<std::vector<std::string_view>> SplitMultipart(std::string_view body,
                                                            const std::string& contentType) {
  const auto at = contentType.find("boundary=");
  if (contentType.rfind("multipart/related", 0) != 0 || at == std::string::npos)
    return Status(StatusCode::kCorrupt, "PACS answer is not multipart/related: " + contentType);
  std::string boundary = contentType.substr(at + 9);
  boundary = boundary.substr(0, boundary.find(';'));
  if (boundary.size() >= 2 && boundary.front() == '"')
    boundary = boundary.substr(1, boundary.size() - 2);
  if (boundary.empty() || boundary.size() > 70)
    return Status(StatusCode::kCorrupt, "multipart boundary malformed");
  const std::string delimiter = "--" + boundary;
  std::vector<std::string_view> parts;
  size_t pos = body.find(delimiter);
  while (pos != std::string::npos) {
    pos += delimiter.size();
    if (body.compare(pos, 2, "--") == 0) return parts;  // the closing delimiter
    const size_t headersEnd = body.find("\r\n\r\n", pos);
    if (headersEnd == std::string::npos) break;
    const size_t next = body.find(std::string("\r\n") + delimiter, headersEnd + 4);
    if (next == std::string::npos) break;
    parts.push_back(body.substr(headersEnd + 4, next - headersEnd - 4));
    pos = next + 2;
  }
  return Status(StatusCode::kCorrupt, "multipart body truncated");
}

}  // namespace pacs
