// The preset dictionary of the video coding's META (docs/format.md, ZMET): zlib's deflate finds
// the transfer function presets and META's keys here, so a META that names a preset deflates to
// about a third. Frozen: a reader must hold the same bytes (its Adler-32 names it in the stream);
// a preset edited later still compresses, only less well.
#include "codec/meta_dictionary.h"

namespace codec {

const std::string_view kMetaDictionary =
    R"({"color":[[120.0,0.6,0.1,0.08],[250.0,0.9,0.25,0.18],[500.0,1.0,0.85,0.75],[1200.0,1.0,1)"
    R"(.0,0.97]],"ibrac_tf":1,"name":"ct-angio","opacity":[[-1024.0,0.0],[120.0,0.0],[220.0,0.6)"
    R"(],[500.0,0.8],[3071.0,0.9]],"opacityUnitDistance":1.0,"shading":{"ambient":0.25,"diffuse)"
    R"(":0.75,"enabled":true,"specular":0.0,"specularPower":16.0},"units":"value"}{"color":[[-9)"
    R"(00.0,0.75,0.45,0.4],[-600.0,0.95,0.7,0.65],[-350.0,1.0,0.85,0.8]],"ibrac_tf":1,"name":"c)"
    R"(t-lung","opacity":[[-1024.0,0.0],[-900.0,0.0],[-750.0,0.12],[-500.0,0.12],[-350.0,0.0],[)"
    R"(3071.0,0.0]],"opacityUnitDistance":1.0,"shading":{"ambient":0.25,"diffuse":0.75,"enabled)"
    R"(":true,"specular":0.0,"specularPower":16.0},"units":"value"}{"color":[[-120.0,0.6,0.3,0.)"
    R"(25],[40.0,0.85,0.45,0.4],[300.0,1.0,0.95,0.9]],"ibrac_tf":1,"name":"ct-soft","opacity":[)"
    R"([-1024.0,0.0],[-120.0,0.0],[0.0,0.08],[100.0,0.3],[300.0,0.9],[3071.0,0.9]],"opacityUnit)"
    R"(Distance":1.0,"shading":{"ambient":0.25,"diffuse":0.75,"enabled":true,"specular":0.0,"sp)"
    R"(ecularPower":16.0},"units":"value"}{"color":[[0.0,0.5,0.3,0.3],[0.4,0.8,0.55,0.5],[0.7,0)"
    R"(.95,0.85,0.75],[1.0,1.0,1.0,0.95]],"ibrac_tf":1,"name":"mr-brain","opacity":[[0.0,0.0],[)"
    R"(0.2,0.0],[0.3,0.02],[0.55,0.02],[0.7,0.7],[1.0,0.9]],"opacityUnitDistance":1.0,"shading")"
    R"(:{"ambient":0.25,"diffuse":0.75,"enabled":true,"specular":0.0,"specularPower":16.0},"uni)"
    R"(ts":"fraction"}{"color":[[-500.0,0.75,0.5,0.4],[0.0,0.93,0.72,0.62],[1000.0,1.0,0.95,0.9)"
    R"(]],"ibrac_tf":1,"name":"ct-skin","opacity":[[-1024.0,0.0],[-500.0,0.0],[-200.0,0.7],[307)"
    R"(1.0,0.9]],"opacityUnitDistance":1.0,"shading":{"ambient":0.25,"diffuse":0.75,"enabled":t)"
    R"(rue,"specular":0.0,"specularPower":16.0},"units":"value"}{"color":[[150.0,0.85,0.75,0.6])"
    R"(,[400.0,0.95,0.9,0.8],[1200.0,1.0,1.0,0.97]],"ibrac_tf":1,"name":"ct-bone","opacity":[[-)"
    R"(1024.0,0.0],[150.0,0.0],[400.0,0.5],[1200.0,0.9],[3071.0,0.9]],"opacityUnitDistance":1.0)"
    R"(,"shading":{"ambient":0.25,"diffuse":0.75,"enabled":true,"specular":0.0,"specularPower":)"
    R"(16.0},"units":"value"}{"color":[[0.0,0.55,0.35,0.3],[0.26,0.93,0.72,0.62],[1.0,1.0,0.92,)"
    R"(0.85]],"ibrac_tf":1,"name":"mr-skin","opacity":[[0.0,0.0],[0.16,0.0],[0.26,0.6],[1.0,0.8)"
    R"(]],"opacityUnitDistance":1.0,"shading":{"ambient":0.25,"diffuse":0.75,"enabled":true,"sp)"
    R"(ecular":0.0,"specularPower":16.0},"units":"fraction"}{"light":"scene","sampleDistance":0)"
    R"(.5,"source":".nii.gz","transferFunction":"volumeFingerprint":)";

}  // namespace codec
