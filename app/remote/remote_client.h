// The client side of the remote protocol as a class: `ibrac connect`, the load benchmark and
// the GUI's connection use it. Holds I-frames only; decodes with R_I (codec::StreamDecoder).
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "app/remote/remote_io.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "codec/study_list.h"

namespace app {

struct RemoteOptions {
  std::string address;  // HOST:PORT
  std::string token;
  ClientTls tls;
  int timeoutSeconds = 30;
  uint32_t volume = 0;  // which of the server's volumes
  std::string series;   // or (protocol 3) a DICOM series by its Series Instance UID
};

// The studies the server offers (protocol 3): patient, date, modality, description, series.
ibr::StatusOr<std::vector<codec::StudyEntry>> ListStudies(const RemoteOptions& options);

class RemoteSession {
 public:
  // Connects, authenticates and reads the scene header. Fails with one line (the server's
  // ERRR text when it refused us).
  static ibr::StatusOr<std::unique_ptr<RemoteSession>> Open(const RemoteOptions& options);
  ~RemoteSession();

  const codec::ArchiveHeader& header() const { return header_; }
  uint32_t sessionId() const { return sessionId_; }
  ibr::Status SendPose(const ibr::CameraPose& pose);
  ibr::Status RequestIFrame();
  // What to show at once for a new camera (StreamDecoder::Preview). May be called from another
  // thread than the one sending and receiving (the GUI's), as ReceiveFrame decodes under a lock.
  // `step` > 1: a coarse pass, R_I on every step-th pixel in each direction, enlarged.
  ibr::StatusOr<ibr::Frame> Preview(const ibr::Camera& camera, int step = 1) const;

  struct Received {
    ibr::Frame frame;
    bool iframe = false;
    uint32_t index = 0;     // the server's frame count in this session
    uint32_t checksum = 0;  // of the final image, checked
    size_t bytes = 0;       // on the wire, framing included
    uint32_t residualPixels = 0;
  };
  // Blocks for the next frame, decodes and checks it.
  ibr::StatusOr<Received> ReceiveFrame(ibr::ExtractedImage* extracted = nullptr);
  uint64_t bytesIn() const { return socket_->bytesIn(); }
  uint64_t bytesOut() const { return socket_->bytesOut(); }
  bool tls() const { return socket_->tls(); }
  // From another thread: ends a ReceiveFrame that waits (the session is over).
  void Abort() { socket_->Abort(); }

 private:
  RemoteSession() = default;
  std::unique_ptr<MessageSocket> socket_;
  codec::ArchiveHeader header_;
  uint32_t sessionId_ = 0;
  mutable std::mutex decoderMutex_;
  std::optional<codec::StreamDecoder> decoder_;
  std::optional<ibr::Camera> lastCamera_;  // the newest frame's: a VFRM may code its change
  std::optional<ibr::Camera> earlierCameras_[2];  // the two before it: layout 2 may predict
  uint32_t lastIndex_ = 0;                 // and its index (the lean layout may imply it)
};

// A link of limited rate and fixed one-way delay, in process: a TCP relay on 127.0.0.1 that
// forwards one connection to `target`, each direction serialised at the rate in packets of at
// most 1448 bytes and then delayed. For measuring motion-to-photon time as over a real link.
class LinkShaper {
 public:
  static ibr::StatusOr<std::unique_ptr<LinkShaper>> Start(const std::string& target,
                                                          double megabitsPerSecond, double delayMs);
  ~LinkShaper();
  std::string address() const;  // where to connect instead of the target

  struct Impl;

 private:
  explicit LinkShaper(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace app
