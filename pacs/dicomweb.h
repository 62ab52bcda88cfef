// A DICOMweb client (QIDO-RS to search, WADO-RS to retrieve) over libcurl, for a PACS behind
// `ibrac serve --pacs URL` (issue 16). HTTP or HTTPS (the system's CAs or a given one), basic
// credentials. Every failure is one line naming the URL's path and the HTTP status or curl's
// reason. Orthanc with its DICOMweb plugin is the reference server (tests/pacs_test.sh).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "codec/study_list.h"
#include "ibr/status.h"

namespace pacs {

struct PacsOptions {
  std::string url;           // the DICOMweb root, e.g. http://host:8042/dicom-web
  std::string user;          // empty: no credentials
  std::string passwordFile;  // the password's first line (not on the command line)
  std::string caFile;        // HTTPS: trust this certificate (else the system's store)
  int timeoutSeconds = 120;  // per request
};

class DicomWebClient {
 public:
  static ibr::StatusOr<std::unique_ptr<DicomWebClient>> Create(const PacsOptions& options);
  ~DicomWebClient();

  // QIDO-RS: every study, each with its series (patient, date, modality, description, sizes).
  ibr::StatusOr<std::vector<codec::StudyEntry>> ListStudies();
  // QIDO-RS: the Study Instance UID of a series; kNotFound when the PACS has no such series.
  ibr::StatusOr<std::string> StudyOfSeries(const std::string& series);
  // WADO-RS: the series' instances as files NNNNN.dcm in `folder` (which must exist).
  // Returns the number of files.
  ibr::StatusOr<size_t> RetrieveSeries(const std::string& study, const std::string& series,
                                       const std::string& folder);

 private:
  DicomWebClient() = default;
  // GET url + path with an Accept header; the body into `out` (or, with `file`, into that file:
  // a series is not held in memory), the Content-Type into `type`.
  ibr::Status Get(const std::string& path, const std::string& accept, std::string* out,
                  std::string* type, const std::string& file = "");
  PacsOptions options_;
  std::string password_;
};

// The parts of a multipart/related body (RFC 2387), given its Content-Type header's boundary;
// views into `body`.
ibr::StatusOr<std::vector<std::string_view>> SplitMultipart(std::string_view body,
                                                            const std::string& contentType);

}  // namespace pacs
