#include "engine/lab/lab_test.hpp"

#include "common/errors.hpp"
#include "common/format.hpp"

namespace dem::lab {

const schema::Schema<LabSettings>& lab_settings_schema() {
  using S = LabSettings;
  using schema::Range;
  static const schema::Schema<S> s = [] {
    std::vector<schema::Field<S>> f = {
        // Damped packings go unstable from 0.82 of the critical step (docs/speed-accuracy.md,
        // stability map), below the engine's own limit of 1: the lab keeps a margin.
        schema::number<S>("dt_factor", "-", Range::open_closed(0, 0.7),
                          "time step as a share of the critical step (damped packings fail from 0.82)",
                          [](S& s) -> double& { return s.dt_factor; }),
        schema::number<S>("local_damping", "-", Range::closed_open(0, 1), "PFC local non-viscous damping coefficient",
                          [](S& s) -> double& { return s.local_damping; }),
        schema::number<S>("loading_speed", "m/s", Range::open_closed(0, 10),
                          "closing speed of the platens, or relative speed of the shear walls",
                          [](S& s) -> double& { return s.loading_speed; }),
        schema::number<S>("stop_fraction", "-", Range::open(0, 1),
                          "stop after the peak once the stress stays below this share of it",
                          [](S& s) -> double& { return s.stop_fraction; }),
        schema::number<S>("max_strain", "-", Range::open_closed(0, 0.5),
                          "hard stop: axial strain, or shear displacement over the box width",
                          [](S& s) -> double& { return s.max_strain; }),
        schema::integer<S>("record_every", "steps", Range::closed(1, 100000), "steps between curve points",
                           [](S& s) -> int& { return s.record_every; }),
        schema::choice<S, Loading>(
            "loading", "how the platens or shear walls move", [](S& s) -> Loading& { return s.loading; },
            {{Loading::fixed, {"fixed", "at loading_speed throughout"}},
             {Loading::adaptive, {"adaptive", "faster while no bond is near failure and none breaks (engine/lab/loading_control.hpp)"}},
             {Loading::adaptive_to_peak,
              {"adaptive_to_peak", "as adaptive until the stress has dropped past the peak, then at loading_speed to the end"}},
             {Loading::elastic_fast,
              {"elastic_fast", "at the largest speed while the specimen is elastic (tangent stiffness at least elastic_share of the stiffest), then at loading_speed to the end"}},
             {Loading::residual_fast,
              {"residual_fast", "at loading_speed until the stress has dropped past the peak, then faster while the stage is stable (tangent within 1 - elastic_share of the stiffest before the peak)"}}}),
        schema::number<S>("speed_factor", "-", Range::closed(1, 64), "adaptive loading: the largest speed over loading_speed",
                          [](S& s) -> double& { return s.speed_factor; }),
        schema::number<S>("slow_utilisation", "-", Range::open_closed(0, 1),
                          "adaptive loading: bond utilisation (load / strength of the most loaded bond) from which it moves at loading_speed",
                          [](S& s) -> double& { return s.slow_utilisation; }),
        schema::number<S>("fast_utilisation", "-", Range::closed_open(0, 1),
                          "adaptive loading: bond utilisation up to which it moves at the largest speed (< slow_utilisation)",
                          [](S& s) -> double& { return s.fast_utilisation; }),
        schema::integer<S>("calm_records", "records", Range::closed(0, 1000),
                           "adaptive loading: curve points without a bond failure before it speeds up again",
                           [](S& s) -> int& { return s.calm_records; }),
        schema::added_later(
            schema::number<S>("elastic_share", "-", Range::open(0, 1),
                              "elastic_fast loading: share of the stiffest tangent stiffness below which damage has begun; residual_fast: 1 - the share of it within which the residual stage is stable",
                              [](S& s) -> double& { return s.elastic_share; }),
            0.9),
    };
    for (auto& field : f) field.group = "lab";
    return schema::Schema<S>("lab setting", std::move(f));
  }();
  return s;
}

std::string to_string(Loading loading) {
  LabSettings s;
  s.loading = loading;
  return lab_settings_schema().text(s, "loading");
}

Loading parse_loading(std::string_view name, std::string_view where) {
  LabSettings s;
  lab_settings_schema().set_choice(s, "loading", name, where);
  return s.loading;
}

void validate(const LabSettings& s, std::string_view where) {
  lab_settings_schema().validate(s, where);
  if (!(s.fast_utilisation < s.slow_utilisation))
    throw_out_of_range(where, "fast_utilisation", s.fast_utilisation,
                       "below slow_utilisation = " + format_number(s.slow_utilisation));
}

}  // namespace dem::lab
