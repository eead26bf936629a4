#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include "mmt/core/timer.h"
#include "strategies_internal.h"

namespace mmt::align {
namespace {

class Gicp : public Strategy {
 public:
  std::string name() const override { return "gicp"; }
  std::string description() const override { return "PCL Generalized-ICP on surface voxels (outside baseline)"; }
  // GICP estimates each point's plane from its 20 nearest neighbours, which must be close by: a
  // sparse subsample spreads them over centimetres. On the paper's turntable pairs (bench align),
  // 800 scattered voxels gave 2.1 deg mean rotation error, 6400 gave 0.54 deg, 25600 0.41 deg at
  // four times the cost.
  int points_per_budget() const override { return 8; }

 protected:
  LocalResult Solve(const FrameObservation& from, const FrameObservation& to, const Rigid3d& start, const AlignOptions& o, PairCache&,
                    std::vector<std::pair<std::string, double>>* ms) const override {
    Timer t;
    auto cloud = [&](const std::vector<Eigen::Vector3f>& pts) {
      pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
      for (const int i : Subsample(static_cast<int>(pts.size()), o.max_points > 0 ? points_per_budget() * o.max_points : 0)) {
        c->push_back(pcl::PointXYZ(pts[i].x(), pts[i].y(), pts[i].z()));
      }
      return c;
    };
    auto src = cloud(from.surface.points), dst = cloud(to.surface.points);
    pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
    gicp.setInputSource(src);
    gicp.setInputTarget(dst);
    gicp.setMaximumIterations(std::max(10, o.outer_iterations * o.max_solver_iterations));
    gicp.setMaxCorrespondenceDistance(10 * to.hull.voxel);
    gicp.setTransformationEpsilon(1e-10);
    const double setup = t.ElapsedMs();
    t.Reset();
    pcl::PointCloud<pcl::PointXYZ> aligned;
    gicp.align(aligned, start.Matrix().cast<float>());
    const Eigen::Matrix4d m = gicp.getFinalTransformation().cast<double>();
    LocalResult r;
    r.motion = Rigid3d(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>());
    r.final_cost = gicp.getFitnessScore();
    r.initial_cost = r.final_cost;
    r.iterations = gicp.nr_iterations_;
    ms->emplace_back("setup", setup);
    ms->emplace_back("solve", t.ElapsedMs());
    return r;
  }
};

}  // namespace

std::unique_ptr<Strategy> MakeGicpStrategy() { return std::make_unique<Gicp>(); }

}  // namespace mmt::align
