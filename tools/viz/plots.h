// Plots of evaluations as PNG, drawn with cairo: the distribution of f over episodes (like the
// paper's Fig. 7, with the loss / win thresholds 0.2 and 0.8) and Table II as stacked bars of
// loss / limited / win beside the paper's numbers.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace firefleet::viz {

// One distribution of f (healthy fraction at the end of an episode), one value per episode.
struct FSeries {
  std::string label;
  std::vector<double> f;  // each in [0, 1]
};

// The `f` array of `firefleet eval --json` output. Throws firefleet::Error naming what is
// missing or out of range.
FSeries FSeriesFromEvalJson(const nlohmann::json& j, const std::string& label);

// Episodes of each outcome class (SPEC §1: loss f <= 0.2, limited, win f > 0.8), counted, so
// that the three add up to the episodes and none is negative.
struct OutcomeCounts {
  int loss = 0, limited = 0, win = 0;
  int episodes() const { return loss + limited + win; }
};
OutcomeCounts CountOutcomes(const std::vector<double>& f);

// The Wilson score interval of a binomial proportion k / n at z (1.96: 95 %); [0, 1] for n = 0.
struct Interval {
  double lo = 0, hi = 1;
};
Interval WilsonInterval(int k, int n, double z = 1.96);

// "loss 12.0% [9.9, 14.5]": the share and its 95 % Wilson interval, in percent.
std::string ShareWithInterval(const char* name, int k, int n);

struct PlotOptions {
  int width_px = 900;
  int height_px = 520;
  int bins = 50;  // histogram bins over [0, 1]
  std::string title;
};

// Histogram of every series (fraction of episodes per bin, outlined so that several overlay,
// each bin with its 95 % Wilson interval as an error bar), with dashed lines at f = 0.2 and 0.8
// and each series' episode count and loss / limited / win shares with their 95 % Wilson
// intervals in the legend.
void WriteFDistributionPlot(const std::vector<FSeries>& series, const std::string& path,
                            const PlotOptions& options);

// One cell of Table II: our fractions and the paper's (absent where the paper has none).
struct Table2Bar {
  std::string label;  // e.g. "1  10 UAVs  4x4  cap 0  station  heuristic"
  double loss = 0, limited = 0, win = 0;
  int episodes = 0;  // ours, 0 when the JSON does not say (then no intervals are drawn)
  std::optional<double> paper_loss, paper_limited, paper_win;
};

// The `cells` of `firefleet table2 --json` output. Throws firefleet::Error naming the bad field.
std::vector<Table2Bar> Table2BarsFromJson(const nlohmann::json& j);

// Two stacked horizontal bars per cell (ours above, the paper's below): loss black, limited
// orange, win green; on ours, whiskers of the 95 % Wilson intervals of loss (at its right end)
// and win (at its left end), and the episode count. The height grows with the number of cells;
// width_px is kept.
void WriteTable2Chart(const std::vector<Table2Bar>& bars, const std::string& path,
                      const PlotOptions& options);

// Colours of the outcome classes in the charts (0xRRGGBB).
inline constexpr unsigned kLossColour = 0x1E1E1E;
inline constexpr unsigned kLimitedColour = 0xF0A020;
inline constexpr unsigned kWinColour = 0x30A040;

}  // namespace firefleet::viz
