#include "study/progress_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>

#include "common/errors.hpp"

namespace dem::study {

namespace {

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto total = static_cast<long long>(std::llround(s));
  char buf[64];
  if (total >= 3600)
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", total / 3600, (total / 60) % 60);
  else if (total >= 60)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", total / 60, total % 60);
  else
    std::snprintf(buf, sizeof buf, "%llds", total);
  return buf;
}

// "[#####.....]" for a share in [0, 1].
std::string bar(double fraction, int width) {
  const int full = static_cast<int>(std::floor(std::clamp(fraction, 0.0, 1.0) * width + 1e-9));
  std::string s(static_cast<std::size_t>(width) + 2, '.');
  s.front() = '[';
  s.back() = ']';
  for (int k = 0; k < full; ++k) s[static_cast<std::size_t>(k) + 1] = '#';
  return s;
}

}  // namespace

std::string to_string(ProgressMode mode) {
  switch (mode) {
    case ProgressMode::live: return "live";
    case ProgressMode::plain: return "plain";
    default: return "none";
  }
}

ProgressMode parse_progress_mode(const std::string& text, const std::string& option) {
  if (text == "live") return ProgressMode::live;
  if (text == "plain") return ProgressMode::plain;
  if (text == "none") return ProgressMode::none;
  throw_unknown(option, "progress mode", text, {"live", "plain", "none"});
}

ProgressMode default_progress_mode(bool stderr_is_terminal, const char* term) {
  if (!stderr_is_terminal || term == nullptr || *term == '\0' || std::strcmp(term, "dumb") == 0)
    return ProgressMode::plain;
  return ProgressMode::live;
}

ProgressView::ProgressView(const ProgressSettings& settings) : settings_(settings), not_started_(settings.total) {
  settings_.workers = std::max(1, settings_.workers);
  settings_.columns = std::max(20, settings_.columns);
}

std::string ProgressView::started(std::size_t index, const std::string& label, const std::string& detail, double max_x,
                                  double now) {
  if (settings_.mode == ProgressMode::none || closed_) return {};
  if (not_started_ > 0) --not_started_;
  Slot& s = slots_[index];
  s.label = label;
  s.t0 = now;
  s.last_print = now;
  s.max_x = max_x;
  // The lowest worker line no running run holds.
  std::set<int> used;
  for (const auto& [i, other] : slots_)
    if (i != index) used.insert(other.line);
  while (used.count(s.line)) ++s.line;
  if (settings_.mode == ProgressMode::plain) return run_line(index, "start " + label + " (" + detail + ")");
  return redraw("", now);
}

std::string ProgressView::progressed(std::size_t index, double x, double stress, std::int64_t failures, double now) {
  if (settings_.mode == ProgressMode::none || closed_) return {};
  auto it = slots_.find(index);
  if (it == slots_.end()) return {};
  Slot& s = it->second;
  s.fraction = s.max_x > 0 ? std::clamp(x / s.max_x, 0.0, 1.0) : 0.0;
  s.x = x;
  s.stress = stress;
  s.failures = failures;
  s.has_point = true;
  if (settings_.mode == ProgressMode::live) return now - last_draw_ >= settings_.redraw_s ? redraw("", now) : "";
  // A line per `step` of the run's way to its strain limit, at most one per interval: a
  // paper-scale campaign logs a few lines per run, not one every few seconds.
  if (now - s.last_print < settings_.interval_s || s.fraction < s.printed_fraction + settings_.step) return {};
  s.last_print = now;
  s.printed_fraction = s.fraction;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s x=%.4g stress=%.4g MPa failures=%lld | %zu/%zu done, ETA %s", s.label.c_str(), x,
                stress * 1e-6, static_cast<long long>(failures), done_, settings_.total, eta_text(now).c_str());
  return run_line(index, buf);
}

std::string ProgressView::finished(std::size_t index, const std::string& what, double wall_s, bool complete,
                                   double now) {
  if (settings_.mode == ProgressMode::none || closed_) return {};
  ++done_;
  if (complete) {
    walls_.push_back(wall_s);
    ++ran_;
  } else {
    ++unfinished_;
  }
  slots_.erase(index);
  const std::string line = run_line(index, what + " in " + duration_text(wall_s) + " | " + std::to_string(done_) + "/" +
                                               std::to_string(settings_.total) + " done, ETA " + eta_text(now));
  return settings_.mode == ProgressMode::live ? redraw(line, now) : line;
}

std::string ProgressView::skipped(std::size_t index, const std::string& what, double now) {
  if (settings_.mode == ProgressMode::none || closed_) return {};
  if (not_started_ > 0) --not_started_;
  ++done_;
  ++skipped_;
  const std::string line = run_line(index, what);
  return settings_.mode == ProgressMode::live ? redraw(line, now) : line;
}

std::string ProgressView::note(const std::string& text, double now) {
  if (settings_.mode == ProgressMode::none || closed_) return {};
  const std::string line = "study: " + text + "\n";
  return settings_.mode == ProgressMode::live ? redraw(line, now) : line;
}

std::string ProgressView::closed(double now) {
  if (settings_.mode == ProgressMode::none || closed_) return {};
  std::string summary = "study: " + std::to_string(done_) + "/" + std::to_string(settings_.total) + " runs done in " +
                        duration_text(now) + ": " + std::to_string(ran_) + " run here";
  if (!walls_.empty()) {
    double sum = 0;
    for (double w : walls_) sum += w;
    summary += " (" + duration_text(sum / static_cast<double>(walls_.size())) + " each on average)";
  }
  summary += ", " + std::to_string(skipped_) + " skipped";
  if (unfinished_ > 0) summary += ", " + std::to_string(unfinished_) + " not complete";
  summary += "\n";
  slots_.clear();
  std::string text;
  if (settings_.mode == ProgressMode::live && drawn_lines_ > 0)
    text = "\r\033[" + std::to_string(drawn_lines_) + "A\033[J";  // the status lines go
  drawn_lines_ = 0;
  text += summary;
  closed_ = true;
  return text;
}

std::string ProgressView::eta_text(double now) const {
  return (walls_.empty() ? "at most " : "") + duration_text(eta(now));
}

// Remaining work (runs not started plus the unfinished share of running ones) times the mean
// run time, spread over the workers. Before a run has finished, the mean is extrapolated from the
// running runs' speed to their strain limit: an upper bound.
double ProgressView::eta(double now) const {
  double mean = std::numeric_limits<double>::quiet_NaN();
  if (!walls_.empty()) {
    double sum = 0;
    for (double w : walls_) sum += w;
    mean = sum / static_cast<double>(walls_.size());
  } else {
    double sum = 0;
    int n = 0;
    for (const auto& [i, s] : slots_)
      if (s.fraction > 0.02) {
        sum += (now - s.t0) / s.fraction;
        ++n;
      }
    if (n > 0) mean = sum / n;
  }
  double remaining = static_cast<double>(not_started_);
  for (const auto& [i, s] : slots_) remaining += 1.0 - s.fraction;
  if (remaining <= 0) return 0;
  return remaining * mean / settings_.workers;
}

std::string ProgressView::run_line(std::size_t index, const std::string& text) const {
  return "study: [" + std::to_string(index + 1) + "/" + std::to_string(settings_.total) + "] " + text + "\n";
}

std::string ProgressView::status_line(const Slot& s, std::size_t index, double now) const {
  char buf[320];
  if (!s.has_point) {
    std::snprintf(buf, sizeof buf, "  worker %d [%zu/%zu] %s  starting  %s", s.line + 1, index + 1, settings_.total,
                  s.label.c_str(), duration_text(now - s.t0).c_str());
  } else {
    std::snprintf(buf, sizeof buf, "  worker %d [%zu/%zu] %s %s %3.0f%%  x=%.3g stress=%.3g MPa failures=%lld  %s",
                  s.line + 1, index + 1, settings_.total, s.label.c_str(), bar(s.fraction, 10).c_str(),
                  100 * s.fraction, s.x, s.stress * 1e-6, static_cast<long long>(s.failures),
                  duration_text(now - s.t0).c_str());
  }
  return cut(buf);
}

std::string ProgressView::sweep_line(double now) const {
  return cut("  " + std::to_string(done_) + "/" + std::to_string(settings_.total) + " done, " +
             std::to_string(slots_.size()) + " running, " + std::to_string(not_started_) + " waiting, " +
             duration_text(now) + " so far, ETA " + eta_text(now));
}

std::string ProgressView::cut(const std::string& line) const {
  const std::size_t max = static_cast<std::size_t>(settings_.columns - 1);
  return line.size() <= max ? line : line.substr(0, max);
}

std::string ProgressView::redraw(const std::string& permanent, double now) {
  std::string out;
  if (drawn_lines_ > 0) out += "\r\033[" + std::to_string(drawn_lines_) + "A\033[J";
  out += permanent;
  // Worker lines in worker order, then the sweep line.
  std::vector<std::pair<int, std::size_t>> order;
  for (const auto& [i, s] : slots_) order.emplace_back(s.line, i);
  std::sort(order.begin(), order.end());
  drawn_lines_ = 0;
  for (const auto& [line, i] : order) {
    out += status_line(slots_.at(i), i, now) + "\n";
    ++drawn_lines_;
  }
  if (!closed_ && done_ < settings_.total) {
    out += sweep_line(now) + "\n";
    ++drawn_lines_;
  }
  last_draw_ = now;
  return out;
}

}  // namespace dem::study
