#pragma once
// What `study sweep` tells the user while it runs, as text: a pure class fed with the sweep's
// events (a run started, reached a point of its curve, finished or was skipped; a note) and the
// time, which returns the text to write to stderr. No clock, no stream, no lock: the sweep's
// reporter (study/sweep.cpp) adds those. Three modes:
//   live  (stderr a terminal): one status line per worker and one for the whole sweep, rewritten
//         in place with ANSI cursor moves; a permanent line per finished run; a summary at the end;
//   plain (a log file, --progress plain): a line when a run starts and ends, one per `step` of a
//         run's way to its strain limit (at most one per `interval_s`), a summary at the end;
//   none  (--quiet, --progress none): nothing.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace dem::study {

enum class ProgressMode { none, plain, live };

std::string to_string(ProgressMode mode);

// "live", "plain" or "none"; anything else throws InputError naming `option` and the values.
ProgressMode parse_progress_mode(const std::string& text, const std::string& option = "--progress");

// live on a terminal whose TERM is set and not "dumb"; plain otherwise (files, pipes).
ProgressMode default_progress_mode(bool stderr_is_terminal, const char* term);

struct ProgressSettings {
  ProgressMode mode = ProgressMode::plain;
  std::size_t total = 0;   // runs in the plan
  int workers = 1;         // runs at once
  double interval_s = 30;  // plain: at most one progress line per run this often ...
  double step = 0.25;      // ... and only once the run has gone this share further
  double redraw_s = 0.5;   // live: at most one redraw of the status lines this often
  int columns = 100;       // live: status lines are cut to columns - 1 characters, so they never wrap
};

class ProgressView {
 public:
  explicit ProgressView(const ProgressSettings& settings);

  // Every call returns the text to write (possibly empty); `now` is seconds since the sweep
  // started. `index` is the run's place in the plan (0-based). `max_x` is the run's strain limit
  // in the abscissa of its progress points (the share of it gone is the run's progress).
  std::string started(std::size_t index, const std::string& label, const std::string& detail, double max_x, double now);
  std::string progressed(std::size_t index, double x, double stress, std::int64_t failures, double now);
  // complete: the run ran to its end here (its time counts for the ETA); otherwise it failed,
  // was interrupted or lost, and `what` says so.
  std::string finished(std::size_t index, const std::string& what, double wall_s, bool complete, double now);
  // A run not run here (already complete, held by another worker).
  std::string skipped(std::size_t index, const std::string& what, double now);
  std::string note(const std::string& text, double now);
  // Clears the live status lines and gives the summary line; later events give no text.
  std::string closed(double now);

  // Remaining time, "at most ..." until a run has finished (runs are then assumed to go to their
  // strain limit, most stop earlier); "?" before anything is known.
  std::string eta_text(double now) const;

 private:
  struct Slot {
    std::string label;
    double t0 = 0, last_print = 0, max_x = 0, fraction = 0, printed_fraction = 0;
    double x = 0, stress = 0;
    std::int64_t failures = 0;
    int line = 0;  // live: which worker line it occupies
    bool has_point = false;
  };

  double eta(double now) const;
  std::string run_line(std::size_t index, const std::string& text) const;
  std::string status_line(const Slot& s, std::size_t index, double now) const;
  std::string sweep_line(double now) const;
  // live: moves back over the status lines, writes `permanent` (whole lines) and draws the
  // status lines again.
  std::string redraw(const std::string& permanent, double now);
  std::string cut(const std::string& line) const;

  ProgressSettings settings_;
  std::map<std::size_t, Slot> slots_;
  std::vector<double> walls_;
  std::size_t not_started_ = 0, done_ = 0, ran_ = 0, skipped_ = 0, unfinished_ = 0;
  int drawn_lines_ = 0;
  double last_draw_ = -1e300;
  bool closed_ = false;
};

}  // namespace dem::study
