#include "kdrrf/viz/render_run.h"

#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "kdrrf/model/atomic_file.h"
#include "kdrrf/viz/canvas.h"
#include "kdrrf/viz/run_file.h"
#include "kdrrf/viz/top_view.h"

namespace kdrrf::viz {
namespace {

namespace fs = std::filesystem;

// One picture, laid out once and drawn twice: <dir>/<name>.svg and <dir>/<name>.png.
void writePicture(const RunFile& run, const PictureSpec& spec, const RenderOptions& options, const fs::path& dir,
                  const std::string& name) {
  const TopView view(run, spec, options.width_px);
  const auto draw = [&view](Canvas& canvas) { view.draw(canvas); };
  writeFileAtomically((dir / (name + ".svg")).string(), renderSvg(view.width(), view.height(), draw));
  writeFileAtomically((dir / (name + ".png")).string(), renderPng(view.width(), view.height(), draw));
}

}  // namespace

void renderRun(const std::string& run_json_path, const std::string& out_dir, const RenderOptions& options) {
  const RunFile run = readRunFile(run_json_path);
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error) throw std::runtime_error(fmt::format("{}: cannot create the folder: {}", out_dir, error.message()));
  if (!fs::is_directory(out_dir)) throw std::runtime_error(fmt::format("{}: not a folder", out_dir));

  writePicture(run, {PictureKind::Start, 0}, options, out_dir, "start");
  writePicture(run, {PictureKind::Final, 0}, options, out_dir, "final");
  if (!options.cycles) return;
  for (size_t i = 0; i < run.cycles.size(); ++i)
    if (run.cycles[i].forest)
      writePicture(run, {PictureKind::Cycle, i}, options, out_dir, fmt::format("cycle_{}", run.cycles[i].cycle));
}

}  // namespace kdrrf::viz
