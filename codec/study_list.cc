#include "codec/study_list.h"

#include <nlohmann/json.hpp>

namespace codec {

using ibr::Status;
using ibr::StatusCode;
using nlohmann::json;

std::vector<uint8_t> EncodeStudyList(const std::vector<StudyEntry>& studies) {
  json list = json::array();
  for (const StudyEntry& s : studies) {
    json series = json::array();
    for (const SeriesEntry& e : s.series)
      series.push_back({{"uid", e.uid},
                        {"index", e.index},
                        {"modality", e.modality},
                        {"description", e.description},
                        {"instances", e.instances}});
    list.push_back({{"uid", s.uid},
                    {"patientName", s.patientName},
                    {"patientId", s.patientId},
                    {"studyDate", s.studyDate},
                    {"description", s.description},
                    {"modalities", s.modalities},
                    {"series", series}});
  }
  // Invalid UTF-8 from a PACS is replaced, never a throw.
  const std::string text =
      json{{"studies", list}}.dump(-1, ' ', false, json::error_handler_t::replace);
  return {text.begin(), text.end()};
}

namespace {
// The list nests four deep; a server that sends more (a megabyte of brackets would make the
// parser build as many nested values) is refused before parsing.
bool NestsAtMost(std::span<const uint8_t> text, int limit) {
  int depth = 0;
  bool inString = false, escaped = false;
  for (uint8_t c : text) {
    if (inString) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return false;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return true;
}
}  // namespace

ibr::StatusOr<std::vector<StudyEntry>> ParseStudyList(std::span<const uint8_t> payload) {
  if (payload.size() > kMaxStudyListBytes)
    return Status(StatusCode::kCorrupt, "study list larger than its bound");
  if (!NestsAtMost(payload, 8)) return Status(StatusCode::kCorrupt, "study list nested too deep");
  try {
    const json j = json::parse(payload.begin(), payload.end());
    std::vector<StudyEntry> out;
    for (const json& s : j.at("studies")) {
      StudyEntry e;
      e.uid = s.at("uid").get<std::string>();
      e.patientName = s.at("patientName").get<std::string>();
      e.patientId = s.at("patientId").get<std::string>();
      e.studyDate = s.at("studyDate").get<std::string>();
      e.description = s.at("description").get<std::string>();
      e.modalities = s.at("modalities").get<std::string>();
      for (const json& r : s.at("series"))
        e.series.push_back({r.at("uid").get<std::string>(), r.at("index").get<int>(),
                            r.at("modality").get<std::string>(),
                            r.at("description").get<std::string>(),
                            r.at("instances").get<uint32_t>()});
      out.push_back(std::move(e));
    }
    return out;
  } catch (const json::exception& e) {
    return Status(StatusCode::kCorrupt, std::string("study list malformed: ") + e.what());
  }
}

}  // namespace codec
