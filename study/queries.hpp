#pragma once
// The query side of the study: what `study list`, `show`, `summary`, `query` and `export`
// print, as text built from read-only queries of the results database (no command reaches
// around ResultsDb::query). Unknown run ids or series names throw dem::InputError.
#include <cstdint>
#include <optional>
#include <string>

#include "store/results_db.hpp"
#include "store/run_queue.hpp"

namespace dem::study {

enum class Format { text, csv, json };

// An aligned text table: numbers right-aligned (reals with 6 significant digits), null as "-".
std::string format_table(const store::QueryResult& result);
std::string format_result(const store::QueryResult& result, Format format);

// Campaigns with their run counts by state (queued, running, stale = running with a heartbeat
// older than stale_after_s, complete, failed).
std::string list_campaigns(const store::ResultsDb& db, Format format,
                           double stale_after_s = store::QueuePolicy{}.stale_after_s);

// One run: its row, parameters, outcomes, series (with point counts), event counts by type,
// artifacts. Text or JSON (csv is refused).
std::string show_run(const store::ResultsDb& db, std::int64_t run_id, Format format);

enum class SummaryTable { both, runs, groups };
// The run_summary view (run_id, campaign, alpha, seed, normal_stress, scale, crack_init_stress,
// peak_stress, residual_stress, failures_total, failures_cst, failures_tst, cst_ratio) and the
// alpha_summary view (mean and sample sd over seeds). csv needs one table.
// Text: the columns that fit 100 characters, one table per campaign and parameter set; wide:
// every column of the views.
std::string summary(const store::ResultsDb& db, const std::optional<std::string>& campaign, Format format,
                    SummaryTable table = SummaryTable::both, bool wide = false);

// A user's read-only statement (ResultsDb::query refuses anything else).
std::string user_query(const store::ResultsDb& db, const std::string& sql, Format format,
                       const std::vector<nlohmann::json>& params = {}, const store::QueryLimits& limits = {});

// A series of a run against the shear displacement: columns shear_displacement, <name>.
std::string export_series(const store::ResultsDb& db, std::int64_t run_id, const std::string& name, Format format);
// The failure events of a run, in order.
std::string export_events(const store::ResultsDb& db, std::int64_t run_id, Format format);

}  // namespace dem::study
