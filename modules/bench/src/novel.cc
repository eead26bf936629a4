#include "mmt/bench/novel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "mmt/capture/capture_folder.h"
#include "mmt/capture/png.h"
#include "mmt/core/error.h"
#include "mmt/core/progress.h"
#include "mmt/core/stats.h"
#include "mmt/hull/visual_hull.h"

namespace mmt::bench {

BenchReport BenchNovel(const BenchNovelOptions& o) {
  o.view.Check();
  const capture::CaptureFolder cap(o.capture);
  const capture::Rig& rig = cap.rig();
  const int K = rig.size();
  if (K < 3) throw Error("bench novel: " + o.capture.string() + " has " + std::to_string(K) + " cameras; leaving one out needs at least three");
  const std::string sequence = o.sequence.empty() ? cap.sequences().front().name : o.sequence;
  const capture::FrameImages frame = cap.LoadFrame(sequence, o.frame, true);
  const hull::HullVolume volume = hull::CaptureVolume(cap, o.view.min_views);

  BenchReport r;
  r.stage = "novel";
  r.scene = o.capture.string();
  r.SetConfig("sequence", sequence);
  r.SetConfig("frame", static_cast<int64_t>(o.frame));
  pipeline::AddNovelViewConfig(o.view, pipeline::NovelVoxel(volume, o.view), &r);

  struct Row {
    std::string camera;
    pipeline::NovelScore score;
    bool ok = false;
  };
  std::vector<Row> rows(K);
  std::vector<double> faces, ms_hull, ms_mesh, ms_render, ms_textured;
  std::vector<Image8> tiles;
  Progress progress("bench novel", K);
  for (int k = 0; k < K; ++k) {
    rows[k].camera = rig.cameras[k].name;
    std::vector<int> sources;
    for (int i = 0; i < K; ++i)
      if (i != k) sources.push_back(i);
    try {
      const pipeline::NovelView v = pipeline::RenderNovelView(rig, frame, sources, rig.cameras[k], volume, o.view);
      rows[k].score = pipeline::ScoreNovelView(v, frame.color[k], frame.mask[k]);
      rows[k].ok = rows[k].score.silhouette_pixels > 0;
      faces.push_back(static_cast<double>(v.mesh.faces.size()));
      ms_hull.push_back(v.ms_hull);
      ms_mesh.push_back(v.ms_mesh);
      ms_render.push_back(v.ms_setup + v.ms_render);
      ms_textured.push_back(v.ms_textured);
      if (!o.figure.empty()) {
        char label[160];
        std::snprintf(label, sizeof label, "%s: real | paper %.2f dB | textured %.2f dB", rows[k].camera.c_str(), rows[k].score.psnr_db,
                      rows[k].score.psnr_mesh_db);
        tiles.push_back(pipeline::NovelTile(v, &frame.color[k], &frame.mask[k], label));
      }
      if (!rows[k].ok) std::printf("note: %s: empty silhouette, not scored\n", rows[k].camera.c_str());
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {  // e.g. the others' hull empty: that camera is not scored
      std::printf("note: %s left out: %s; not scored\n", rows[k].camera.c_str(), e.what());
    }
    progress.Advance();
  }
  progress.Finish();

  int scored = 0;
  pipeline::NovelScore mean;
  for (const Row& row : rows) {
    if (!row.ok) continue;
    ++scored;
    mean.psnr_db += row.score.psnr_db;
    mean.ssim += row.score.ssim;
    mean.psnr_mesh_db += row.score.psnr_mesh_db;
    mean.ssim_mesh += row.score.ssim_mesh;
    mean.coverage += row.score.coverage;
    mean.psnr_covered_db += row.score.psnr_covered_db;
  }
  if (scored == 0) throw Error("bench novel: no camera of " + o.capture.string() + " could be rendered from the others and scored");
  for (double* m : {&mean.psnr_db, &mean.ssim, &mean.psnr_mesh_db, &mean.ssim_mesh, &mean.coverage, &mean.psnr_covered_db}) *m /= scored;
  pipeline::AddNovelScore(mean, "", &r);
  r.SetMetric("cameras_scored", scored);
  r.SetMetric("faces", Median(faces));
  pipeline::NovelScore none;
  none.psnr_db = none.ssim = none.psnr_mesh_db = none.ssim_mesh = none.coverage = none.psnr_covered_db = std::nan("");
  for (const Row& row : rows) pipeline::AddNovelScore(row.ok ? row.score : none, "." + row.camera, &r);
  r.SetTiming("hull", Median(ms_hull));
  r.SetTiming("mesh", Median(ms_mesh));
  r.SetTiming("render", Median(ms_render));
  r.SetTiming("textured", Median(ms_textured));

  if (!o.figure.empty() && !tiles.empty()) {
    // Tiles in rows of three, on white.
    const int per_row = std::min<int>(3, static_cast<int>(tiles.size()));
    int tile_w = 0, tile_h = 0;
    for (const auto& t : tiles) tile_w = std::max(tile_w, t.width), tile_h = std::max(tile_h, t.height);
    const int rows_n = (static_cast<int>(tiles.size()) + per_row - 1) / per_row;
    Image8 figure(per_row * tile_w, rows_n * tile_h, 3);
    std::fill(figure.data.begin(), figure.data.end(), uint8_t{255});
    for (size_t i = 0; i < tiles.size(); ++i) {
      const Image8& t = tiles[i];
      const int x0 = static_cast<int>(i % per_row) * tile_w, y0 = static_cast<int>(i / per_row) * tile_h;
      for (int y = 0; y < t.height; ++y)
        std::copy_n(&t.data[static_cast<size_t>(y) * t.width * 3], t.width * 3, &figure.data[(static_cast<size_t>(y0 + y) * figure.width + x0) * 3]);
    }
    capture::WriteImagePng(figure, o.figure);
  }
  return r;
}

}  // namespace mmt::bench
