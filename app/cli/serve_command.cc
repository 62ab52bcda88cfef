// `ibrac serve`: the server (app/remote/remote.h).
#include "app/cli/command_line.h"

#include "app/remote/remote.h"

namespace app {

void AddServeCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<ServeOptions>();
  auto* cmd = cli->add_subcommand(
      "serve", "keep the volume and stream I-frames and residuals to clients (docs/protocol.md)");
  AddScene(cmd, &o->scene, false);
  // A live session keeps the warp on however slowly the camera moves: the client's immediate
  // preview of a new pose is the warp of its last frame, which needs the depth.
  o->video.warpMinDegrees = 0;
  o->scene.references = "newest";  // a live session predicts from the newest I-frame
  // ... and a client decodes a MED-coded I-frame in a quarter of a JPEG XL one's time (6.7
  // against 27 ms at 512x512; docs/format.md): a live session keeps the seed's plane coder.
  o->scene.planeCoder = "med";
  AddVideo(cmd, &o->coding, &o->video);
  cmd->add_option("more", o->moreVolumes, "further volumes (a client picks one with --volume N)");
  cmd->add_option("--listen", o->listen, "HOST:PORT (port 0: any free one, printed)");
  cmd->add_option("--token-file", o->tokenFile, "file holding the shared token")->required();
  cmd->add_option("--max-sessions", o->maxSessions, "concurrent clients")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--timeout", o->timeoutSeconds, "seconds a client may stay silent")
      ->check(CLI::Range(1, 3600));
  cmd->add_option("--nice", o->nice,
                  "lower the server's priority by this much (0-19; its renders yield to a viewer "
                  "or GUI on the same machine)")
      ->check(CLI::Range(0, 19));
  cmd->add_option("--tls-cert", o->tls.certFile, "TLS: the server's certificate chain (PEM)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--tls-key", o->tls.keyFile, "TLS: its private key (PEM)")
      ->check(CLI::ExistingFile);
  auto* pacs = cmd->add_option("--pacs", o->pacs.url,
                               "DICOMweb root of a PACS (QIDO-RS, WADO-RS): its series are offered "
                               "in the study list and retrieved when a client opens one");
  cmd->add_option("--pacs-user", o->pacs.user, "PACS user (basic authentication)")->needs(pacs);
  cmd->add_option("--pacs-password-file", o->pacs.passwordFile, "file holding the PACS password")
      ->check(CLI::ExistingFile)
      ->needs(pacs);
  cmd->add_option("--pacs-ca", o->pacs.caFile, "HTTPS: trust this certificate (PEM)")
      ->check(CLI::ExistingFile)
      ->needs(pacs);
  cmd->add_option("--pacs-cache", o->pacsCache, "folder for retrieved series")->needs(pacs);
  cmd->add_option("--pacs-cache-mb", o->pacsCacheMb, "at most this many MiB of retrieved series")
      ->check(CLI::Range(1, 1 << 24))
      ->needs(pacs);
  OnChosen(cmd, chosen, [o] { return RunServe(*o); });
}

}  // namespace app
