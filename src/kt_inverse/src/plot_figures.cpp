// The two figures of the tools, after the paper's Fig. 4 (loss history) and Fig. 5 (desired vs achieved tips).
#include <stdexcept>

#include "kt_inverse/plot.hpp"

namespace kt_inverse::plot {

Image renderLossHistory(const std::vector<int>& epoch, const std::vector<double>& train_loss,
                        const std::vector<double>& test_loss, const std::string& title) {
  if (train_loss.size() != epoch.size() || test_loss.size() != epoch.size()) {
    throw std::invalid_argument("renderLossHistory: epoch, train and test losses differ in length (" + title + ")");
  }
  Chart chart;
  chart.title = title;
  chart.x.title = "epoch";
  chart.y = {"loss (MSE, normalised)", true, std::nullopt, std::nullopt};
  if (!epoch.empty()) chart.x.min = epoch.front();
  const std::vector<double> x(epoch.begin(), epoch.end());
  chart.series.push_back({"train", x, train_loss, Rgb{31, 119, 180}});
  chart.series.push_back({"test", x, test_loss, Rgb{255, 127, 14}});
  return renderChart(chart);
}

Image renderTipScatter(const std::vector<Eigen::Vector3d>& desired, const std::vector<Eigen::Vector3d>& achieved,
                       const std::string& title) {
  ScatterChart chart;
  chart.title = title;
  chart.colour_title = "depth x (mm)";
  chart.x.title = "y (mm)";
  chart.y.title = "z (mm)";
  const auto points = [](const std::vector<Eigen::Vector3d>& tips, const std::string& label,
                         ColouredPoints::Marker marker, int radius) {
    ColouredPoints set{label, {}, {}, {}, marker, radius};
    for (const Eigen::Vector3d& p : tips) {
      set.x.push_back(1e3 * p.y());
      set.y.push_back(1e3 * p.z());
      set.c.push_back(1e3 * p.x());
    }
    return set;
  };
  // Rings first: the smaller achieved dots stay visible inside them.
  chart.sets.push_back(points(desired, "desired", ColouredPoints::kRing, 7));
  chart.sets.push_back(points(achieved, "achieved", ColouredPoints::kFilledCircle, 4));
  return renderScatter(chart);
}

}  // namespace kt_inverse::plot
