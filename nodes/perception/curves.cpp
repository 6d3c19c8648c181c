#include "perception/curves.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "navgraph/base/violation.hpp"

namespace navgraph::perception {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRateTolerance = 1e-12;

void CheckRate(const char* function, const char* name, double value) {
  if (!(value >= 0.0 && value <= 1.0)) {
    std::ostringstream out;
    out << function << ": " << name << " = " << value << " is not in [0, 1]";
    throw std::invalid_argument(out.str());
  }
}

// ---- plotting --------------------------------------------------------------------------

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);
const cv::Scalar kChance(150, 150, 150);
// Tableau-like colours, BGR.
const cv::Scalar kPalette[] = {{180, 119, 31},  {14, 127, 255}, {44, 160, 44},  {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140},  {194, 119, 227}};
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar SeriesColour(std::size_t i) { return kPalette[i % std::size(kPalette)]; }

std::string Fixed(double value, int digits) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}

// The plotting area of one panel and its data-to-pixel map (both axes 0..1).
struct Panel {
  cv::Rect area;
  cv::Point At(double x, double y) const {
    return {area.x + static_cast<int>(std::lround(x * area.width)),
            area.y + static_cast<int>(std::lround((1.0 - y) * area.height))};
  }
};

void PutCentred(cv::Mat& image, const std::string& text, cv::Point centre, double scale,
                int thickness = 1) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, thickness, &baseline);
  cv::putText(image, text, {centre.x - size.width / 2, centre.y + size.height / 2}, kFont, scale,
              kBlack, thickness, cv::LINE_AA);
}

// Text turned 90° counter-clockwise (a y-axis label), centred on centre.
void PutVertical(cv::Mat& image, const std::string& text, cv::Point centre, double scale) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat strip(size.height + baseline + 4, size.width + 4, image.type(), cv::Scalar::all(255));
  cv::putText(strip, text, {2, size.height + 2}, kFont, scale, kBlack, 1, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect target(centre.x - turned.cols / 2, centre.y - turned.rows / 2, turned.cols,
                        turned.rows);
  const cv::Rect clipped = target & cv::Rect(0, 0, image.cols, image.rows);
  if (clipped.area() == 0) return;
  turned(cv::Rect(clipped.x - target.x, clipped.y - target.y, clipped.width, clipped.height))
      .copyTo(image(clipped));
}

void DashedLine(cv::Mat& image, cv::Point a, cv::Point b, const cv::Scalar& colour) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  const int dashes = std::max(1, static_cast<int>(length / 12.0));
  for (int i = 0; i < dashes; ++i) {
    const double t0 = static_cast<double>(i) / dashes;
    const double t1 = t0 + 0.5 / dashes;
    const cv::Point p0(static_cast<int>(a.x + t0 * (b.x - a.x)),
                       static_cast<int>(a.y + t0 * (b.y - a.y)));
    const cv::Point p1(static_cast<int>(a.x + t1 * (b.x - a.x)),
                       static_cast<int>(a.y + t1 * (b.y - a.y)));
    cv::line(image, p0, p1, colour, 1, cv::LINE_AA);
  }
}

// Frame, grid, ticks, tick labels, axis labels and title of one panel.
void DrawAxes(cv::Mat& image, const Panel& panel, const std::string& title,
              const std::string& x_label, const std::string& y_label) {
  for (int i = 0; i <= 10; ++i) {
    const double v = i / 10.0;
    const bool labelled = i % 2 == 0;
    cv::line(image, panel.At(v, 0), panel.At(v, 1), kGrid, 1);
    cv::line(image, panel.At(0, v), panel.At(1, v), kGrid, 1);
    const int tick = labelled ? 7 : 4;
    const cv::Point bottom = panel.At(v, 0);
    const cv::Point left = panel.At(0, v);
    cv::line(image, bottom, bottom + cv::Point(0, tick), kBlack, 1);
    cv::line(image, left, left - cv::Point(tick, 0), kBlack, 1);
    if (labelled) {
      PutCentred(image, Fixed(v, 1), bottom + cv::Point(0, 20), 0.42);
      PutCentred(image, Fixed(v, 1), left - cv::Point(28, 0), 0.42);
    }
  }
  cv::rectangle(image, panel.area, kBlack, 1);
  const cv::Point bottom_centre = panel.At(0.5, 0);
  PutCentred(image, x_label, bottom_centre + cv::Point(0, 44), 0.55);
  PutVertical(image, y_label, panel.At(0, 0.5) - cv::Point(58, 0), 0.55);
  PutCentred(image, title, panel.At(0.5, 1) - cv::Point(0, 16), 0.65, 2);
}

template <typename Point, typename Xy>
void DrawCurve(cv::Mat& image, const Panel& panel, const std::vector<Point>& points, Xy xy,
               const cv::Scalar& colour) {
  std::vector<cv::Point> pixels;
  pixels.reserve(points.size());
  for (const Point& p : points) {
    const auto [x, y] = xy(p);
    const cv::Point pixel = panel.At(x, y);
    if (pixels.empty() || pixel != pixels.back()) pixels.push_back(pixel);
  }
  if (pixels.size() == 1) pixels.push_back(pixels.front());
  cv::polylines(image, pixels, false, colour, 2, cv::LINE_AA);
}

// A boxed legend whose bottom-left (left_aligned) or bottom-right corner is at corner.
void DrawLegend(cv::Mat& image, const std::vector<std::pair<std::string, cv::Scalar>>& entries,
                cv::Point corner, bool left_aligned) {
  constexpr double kScale = 0.45;
  constexpr int kRow = 20;
  constexpr int kSwatch = 22;
  int width = 0;
  for (const auto& entry : entries) {
    int baseline = 0;
    width = std::max(width, cv::getTextSize(entry.first, kFont, kScale, 1, &baseline).width);
  }
  const int box_w = width + kSwatch + 22;
  const int box_h = static_cast<int>(entries.size()) * kRow + 10;
  const cv::Rect box(left_aligned ? corner.x : corner.x - box_w, corner.y - box_h, box_w, box_h);
  cv::rectangle(image, box, cv::Scalar::all(255), cv::FILLED);
  cv::rectangle(image, box, kChance, 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = box.y + 15 + static_cast<int>(i) * kRow;
    cv::line(image, {box.x + 6, y}, {box.x + 6 + kSwatch, y}, entries[i].second, 2, cv::LINE_AA);
    cv::putText(image, entries[i].first, {box.x + kSwatch + 14, y + 5}, kFont, kScale, kBlack, 1,
                cv::LINE_AA);
  }
}

}  // namespace

Curves ComputeCurves(std::span<const double> scores, std::span<const int> labels) {
  if (scores.size() != labels.size()) {
    std::ostringstream out;
    out << "ComputeCurves: " << scores.size() << " scores but " << labels.size() << " labels";
    throw std::invalid_argument(out.str());
  }
  if (scores.empty()) throw std::invalid_argument("ComputeCurves: no scores");
  Curves curves;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    if (!std::isfinite(scores[i])) {
      std::ostringstream out;
      out << "ComputeCurves: scores[" << i << "] = " << scores[i] << " is not finite";
      throw std::invalid_argument(out.str());
    }
    if (labels[i] != 0 && labels[i] != 1) {
      std::ostringstream out;
      out << "ComputeCurves: labels[" << i << "] = " << labels[i] << " is neither 0 nor 1";
      throw std::invalid_argument(out.str());
    }
    (labels[i] == 1 ? curves.positives : curves.negatives) += 1;
  }
  if (curves.positives == 0 || curves.negatives == 0) {
    std::ostringstream out;
    out << "ComputeCurves: needs at least one positive and one negative label (positives = "
        << curves.positives << ", negatives = " << curves.negatives << ")";
    throw std::invalid_argument(out.str());
  }

  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });

  const double positives = static_cast<double>(curves.positives);
  const double negatives = static_cast<double>(curves.negatives);
  curves.roc.push_back({0.0, 0.0, kInf});
  curves.pr.push_back({0.0, 1.0, kInf});
  std::size_t tp = 0;
  std::size_t fp = 0;
  // Fawcett's Algorithm 2: emit a point only after the last sample of a tied score.
  for (std::size_t i = 0; i < order.size();) {
    const double score = scores[order[i]];
    for (; i < order.size() && scores[order[i]] == score; ++i) {
      (labels[order[i]] == 1 ? tp : fp) += 1;
    }
    const double recall = static_cast<double>(tp) / positives;
    curves.roc.push_back({static_cast<double>(fp) / negatives, recall, score});
    curves.pr.push_back({recall, static_cast<double>(tp) / static_cast<double>(tp + fp), score});
  }

  for (std::size_t k = 1; k < curves.roc.size(); ++k) {
    const RocPoint& a = curves.roc[k - 1];
    const RocPoint& b = curves.roc[k];
    curves.roc_auc += (b.fpr - a.fpr) * 0.5 * (a.tpr + b.tpr);
    curves.average_precision +=
        (curves.pr[k].recall - curves.pr[k - 1].recall) * curves.pr[k].precision;
  }
  return curves;
}

double RocAuc(std::span<const double> scores, std::span<const int> labels) {
  return ComputeCurves(scores, labels).roc_auc;
}

double PrecisionAtRecall(const Curves& curves, double min_recall) {
  CheckRate("PrecisionAtRecall", "min_recall", min_recall);
  double best = 0.0;
  for (std::size_t k = 1; k < curves.pr.size(); ++k) {
    if (curves.pr[k].recall >= min_recall - kRateTolerance) {
      best = std::max(best, curves.pr[k].precision);
    }
  }
  return best;
}

double RecallAtPrecision(const Curves& curves, double min_precision) {
  CheckRate("RecallAtPrecision", "min_precision", min_precision);
  double best = 0.0;
  for (std::size_t k = 1; k < curves.pr.size(); ++k) {
    if (curves.pr[k].precision >= min_precision - kRateTolerance) {
      best = std::max(best, curves.pr[k].recall);
    }
  }
  return best;
}

OperatingPoint ThresholdForRecall(const Curves& curves, double target_recall) {
  CheckRate("ThresholdForRecall", "target_recall", target_recall);
  for (std::size_t k = 1; k < curves.pr.size(); ++k) {
    if (curves.pr[k].recall >= target_recall - kRateTolerance) {
      return {curves.pr[k].threshold, curves.pr[k].recall, curves.pr[k].precision,
              curves.roc[k].fpr};
    }
  }
  throw std::invalid_argument("ThresholdForRecall: the curves are empty");
}

void WriteCurvesCsv(const Curves& curves, const std::string& prefix) {
  const auto write = [](const std::string& path, const char* header, const auto& points,
                        auto columns) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("WriteCurvesCsv: cannot open '" + path + "' for writing");
    out << header << '\n';
    char row[96];
    for (const auto& p : points) {
      const auto [a, b, threshold] = columns(p);
      std::snprintf(row, sizeof(row), "%.17g,%.17g,%.17g\n", a, b, threshold);
      out << row;
    }
    out.flush();
    if (!out) throw std::runtime_error("WriteCurvesCsv: cannot write '" + path + "'");
  };
  write(prefix + "roc.csv", "fpr,tpr,threshold", curves.roc, [](const RocPoint& p) {
    return std::tuple{p.fpr, p.tpr, p.threshold};
  });
  write(prefix + "pr.csv", "recall,precision,threshold", curves.pr, [](const PrPoint& p) {
    return std::tuple{p.recall, p.precision, p.threshold};
  });
}

void PlotCurvesPng(const std::string& path, std::span<const CurveSeries> series,
                   const PlotOptions& options) {
  if (series.empty()) throw std::invalid_argument("PlotCurvesPng: no series to plot");
  if (options.width < 400 || options.height < 300) {
    throw std::invalid_argument("PlotCurvesPng: " +
                                base::Violation("width",
                                                std::to_string(options.width) +
                                                    ", height = " + std::to_string(options.height),
                                                "width >= 400 and height >= 300"));
  }
  cv::Mat image(options.height, options.width, CV_8UC3, cv::Scalar::all(255));
  const int top = options.title.empty() ? 40 : 70;
  const int half = options.width / 2;
  const auto make_panel = [&](int x0) {
    const int left = 80;
    const int right = 20;
    const int bottom = 62;
    return Panel{cv::Rect(x0 + left, top, half - left - right, options.height - top - bottom)};
  };
  const Panel roc_panel = make_panel(0);
  const Panel pr_panel = make_panel(half);
  if (!options.title.empty()) PutCentred(image, options.title, {options.width / 2, 22}, 0.7, 2);
  DrawAxes(image, roc_panel, "ROC", "False positive rate", "True positive rate");
  DrawAxes(image, pr_panel, "Precision-recall", "Recall", "Precision");

  DashedLine(image, roc_panel.At(0, 0), roc_panel.At(1, 1), kChance);
  const Curves& first = series.front().curves;
  const std::size_t total = first.positives + first.negatives;
  if (total > 0) {
    const double base = static_cast<double>(first.positives) / static_cast<double>(total);
    DashedLine(image, pr_panel.At(0, base), pr_panel.At(1, base), kChance);
  }

  std::vector<std::pair<std::string, cv::Scalar>> roc_legend;
  std::vector<std::pair<std::string, cv::Scalar>> pr_legend;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const cv::Scalar colour = SeriesColour(i);
    const Curves& c = series[i].curves;
    DrawCurve(
        image, roc_panel, c.roc,
        [](const RocPoint& p) {
          return std::pair{p.fpr, p.tpr};
        },
        colour);
    DrawCurve(
        image, pr_panel, c.pr,
        [](const PrPoint& p) {
          return std::pair{p.recall, p.precision};
        },
        colour);
    roc_legend.emplace_back(series[i].name + " (AUC " + Fixed(c.roc_auc, 3) + ")", colour);
    pr_legend.emplace_back(series[i].name + " (AP " + Fixed(c.average_precision, 3) + ")", colour);
  }
  const cv::Point roc_corner = roc_panel.At(1, 0) + cv::Point(-8, -8);
  const cv::Point pr_corner = pr_panel.At(0, 0) + cv::Point(8, -8);
  DrawLegend(image, roc_legend, roc_corner, false);
  DrawLegend(image, pr_legend, pr_corner, true);

  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png)) {
    throw std::runtime_error("PlotCurvesPng: PNG encoding failed for '" + path + "'");
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("PlotCurvesPng: cannot open '" + path + "' for writing");
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  out.flush();
  if (!out) throw std::runtime_error("PlotCurvesPng: cannot write '" + path + "'");
}

void PlotCurvesPng(const std::string& path, const Curves& curves, const std::string& name,
                   const PlotOptions& options) {
  const CurveSeries one{name, curves};
  PlotCurvesPng(path, std::span<const CurveSeries>(&one, 1), options);
}

}  // namespace navgraph::perception
