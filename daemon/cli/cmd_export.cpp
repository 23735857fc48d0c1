// `changemon export --state DIR [--out DIR]`: loads the newest valid snapshot of a state
// directory and writes files a person can look at: map.ply (occupied voxel centres coloured by
// instance or by change state), instances.json (instance_t's field names) and topdown.png (the
// map seen from above with instance boxes, ids and a scale bar).

#include <cstdio>
#include <string>

#include "daemon/cli/command.h"
#include "daemon/util/arg_parser.h"
#include "mapping/io/atomic_file.h"
#include "mapping/io/map_export.h"
#include "mapping/io/map_export_content.h"
#include "mapping/io/map_state.h"
#include "mapping/io/state_store.h"

namespace changemon {
namespace {

int runExport(int argc, char** argv) {
  std::string state_dir, out_dir = ".", color = "instance", ply_format = "binary", up = "auto";
  std::string mpp_text;
  bool tentative = false;
  ArgParser args("changemon export",
                 "Writes map.ply, instances.json and topdown.png from the newest valid state\n"
                 "snapshot in a state directory (an older generation if the newest is damaged).");
  args.option("state", "DIR", "state directory (state-<generation>.chm files)", &state_dir);
  args.option("out", "DIR", "where to write the files (default: the current directory)", &out_dir);
  args.option("color", "instance|change",
              "colour voxels by instance id (default) or by the instance's change state", &color);
  args.option("ply", "binary|ascii", "PLY encoding (default binary)", &ply_format);
  args.option("up", "auto|x|y|z",
              "vertical axis of the world for the top-down view (default: least extent)", &up);
  args.option("metres-per-pixel", "M", "top-down scale (default 0.01)", &mpp_text);
  args.flag("tentative", "also colour and list tentative (unconfirmed) instances", &tentative);
  if (auto code = args.parse(argc, argv)) return *code;

  auto usageError = [&](const std::string& msg) {
    std::fprintf(stderr, "changemon export: %s\n\n%s", msg.c_str(), args.usage().c_str());
    return 2;
  };
  if (state_dir.empty()) return usageError("--state is required");
  if (color != "instance" && color != "change")
    return usageError("--color must be instance or change, not '" + color + "'");
  if (ply_format != "binary" && ply_format != "ascii")
    return usageError("--ply must be binary or ascii, not '" + ply_format + "'");
  TopDownOptions topdown;
  if (up == "x" || up == "y" || up == "z") {
    topdown.up_axis = up[0] - 'x';
  } else if (up != "auto") {
    return usageError("--up must be auto, x, y or z, not '" + up + "'");
  }
  if (!mpp_text.empty()) {
    if (!parseOptionNumber("metres-per-pixel", mpp_text, &topdown.metres_per_pixel)) return 2;
    if (!(topdown.metres_per_pixel > 0)) return usageError("--metres-per-pixel must be positive");
  }

  StateStore store(state_dir);
  LoadResult loaded = store.loadNewestValid();
  for (const auto& problem : loaded.problems)
    std::fprintf(stderr, "changemon export: skipped %s\n", problem.c_str());
  if (!loaded.loaded) {
    std::fprintf(stderr, "changemon export: no valid state snapshot in %s\n", state_dir.c_str());
    return 1;
  }
  try {
    MapState state = restoreMapState(loaded.snapshot);
    ExportContent content = collectExportContent(
        *state.tree, *state.registry,
        color == "change" ? ExportColoring::kChangeState : ExportColoring::kInstance, tentative);
    makeDirectories(out_dir);
    const std::string ply = out_dir + "/map.ply", json = out_dir + "/instances.json",
                      png = out_dir + "/topdown.png";
    writePly(ply, content.points,
             ply_format == "ascii" ? PlyEncoding::kAscii : PlyEncoding::kBinaryLittleEndian);
    writeFileAtomic(json, instancesToJson(content.instances) + "\n");
    topdown.voxel_size = state.tree->getResolution();
    TopDownInfo info = writeTopDownPng(png, content.points, content.boxes, topdown);
    std::printf("loaded %s (generation %lld)\n", loaded.path.c_str(),
                static_cast<long long>(loaded.generation));
    std::printf("wrote %s (%zu voxels), %s (%zu instances), %s (%dx%d px, %.3g m/px, up %c)\n",
                ply.c_str(), content.points.size(), json.c_str(), content.instances.size(),
                png.c_str(), info.width, info.height, info.metres_per_pixel,
                static_cast<char>('x' + info.up_axis));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "changemon export: %s: %s\n", loaded.path.c_str(), e.what());
    return 1;
  }
}

}  // namespace
}  // namespace changemon

CHANGEMON_COMMAND("export", "write map.ply, instances.json and topdown.png from a state directory",
                  changemon::runExport);
