/* hertzchain — the integrators (velocity Verlet, Blanes–Moan 4th order;
 * plain or compensated precision) and their sampling.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A run is deterministic: the trajectory depends only on the spec (dt is
 * derived from it), never on what is recorded, on the thread that runs it,
 * or on where it was checkpointed and resumed.  Samples are taken at whole
 * step indices (step k is t = k*dt), so the recorded streams are a pure
 * function of the spec and the record plan.
 *
 * Samples stream out through an hc_sink as they are made; the engine keeps
 * O(n) memory whatever the run's length.
 */
#ifndef HERTZCHAIN_SIM_H
#define HERTZCHAIN_SIM_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "hertzchain/error.h"
#include "hertzchain/spec.h"
#include "hertzchain/system.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped whenever a change can alter any recorded number; part of the
 * daemon's cache key and of every checkpoint. */
#define HC_ENGINE_VERSION "hertzchain-engine-2"

/* The series interval the analyses consume (unless the stored series is
 * finer): they see the run at this rate whatever is stored. */
#define HC_ANALYSIS_RATE_US 1.0

/* What the engine records, in µs of simulated time; 0 switches a stream
 * off.  Built from the spec's "record" section (hc_record_plan_from_spec:
 * what is STORED) and given the analyses' own rates by
 * hc_analysis_extend_plan (what is ANALYSED, never stored unless the spec
 * asks).  The engine emits a sample at every step where either clock of a
 * stream fires; hc_sim_sample_purpose tells a sink which. */
typedef struct hc_record_plan {
    double series_every_us;                 /* stored series */
    double ke_density_every_us;             /* stored only */
    int n_grains;                           /* listed grains, 1-based */
    int grains[HC_MAX_LISTED_GRAINS];
    double grains_every_us;                 /* stored listed velocities */
    double late_fraction;                   /* late window = last fraction */
    double late_every_us;                   /* all velocities in the window */
    bool late_stored;                       /* the spec asked for them */
    double energies_every_us;               /* per-grain energies (analysed
                                               only) */
    double series_analysis_every_us;        /* series the analyses see */
    double grains_analysis_every_us;        /* listed velocities they see */
} hc_record_plan;

/* The plan the spec's own "record" section asks for.  Returns HC_OK, or
 * HC_EINVAL with err naming the field (a NULL argument, a listed-grain
 * count outside 0 … HC_MAX_LISTED_GRAINS, a grain outside 1 … n); *plan is
 * then all zero. */
int hc_record_plan_from_spec(const hc_spec *spec, hc_record_plan *plan,
                             hc_error *err);

/* The default "record" section of a spec, from a row budget: what the
 * figures need, not what the engine can produce (the analyses see the run
 * at their own rate whatever is stored).  For each field not in given (a
 * mask of HC_RECORD_GIVEN_*), with t = t_end_us:
 *   every_us             1 µs when t <= 20 000 µs, else the smallest
 *                        1-2-5 value >= t / 20 000 (<= 20 001 rows);
 *   ke_density_every_us  rows = min(4 000, 256 000 / n) (<= 2 MB raw),
 *                        every = the smallest 1-2-5 value >= t / rows and
 *                        >= 1 µs; off when rows < 100 (n > 2 560);
 *   grain_velocities_every_us  the series interval.
 * A field the spec gives is kept exactly (and counted at submission). */
#define HC_RECORD_GIVEN_EVERY 1u
#define HC_RECORD_GIVEN_KE_DENSITY 2u
#define HC_RECORD_GIVEN_GRAINS_EVERY 4u
#define HC_BUDGET_SERIES_ROWS 20000.0
#define HC_BUDGET_KE_ROWS 4000.0
#define HC_BUDGET_KE_VALUES 256000.0
#define HC_BUDGET_KE_MIN_ROWS 100.0
void hc_record_budget_apply(hc_spec *spec, unsigned given);

/* What a run will store and how much work it is, from the spec and its
 * (extended) plan alone, without running it: the rows of every stream the
 * engine will emit, counted with the very clocks hc_sim_new sets up.
 * Bytes are raw (8 per value and 8 per row for its step), an upper bound
 * of what the store writes (it may compress). */
typedef struct hc_stream_cost {
    int64_t rows;               /* stored rows (0: not stored) */
    int64_t analysed_rows;      /* rows the analyses are fed */
    size_t ncols;               /* values per row, t_us included */
    double bytes;               /* stored bytes, raw */
} hc_stream_cost;

typedef struct hc_record_cost {
    double dt_us;
    int64_t steps;
    double grain_steps;         /* n x steps: the job-size limit's measure */
    hc_stream_cost streams[5];  /* indexed by hc_stream */
    double stream_bytes;        /* sum over the stored streams */
    double checkpoint_bytes;    /* the integrator's checkpoint */
} hc_record_cost;

/* Name of a stream ("series", "ke_density", "grain_velocities",
 * "late_velocities", "grain_energies"); NULL out of range. */
const char *hc_stream_name(int stream);

/* Fill *out for spec (checked here: HC_EINVAL naming the field) with plan.
 * Allocates and frees the chain's system (O(n)); HC_ENOMEM. */
int hc_record_cost_predict(const hc_spec *spec, const hc_record_plan *plan,
                           hc_record_cost *out, hc_error *err);

/* One row of the series.  Units: t in µs, energies in J (mg·mm²/µs²),
 * speeds in mm/µs, forces in mg·mm/µs² (= kN), impulses in mg·mm/µs
 * (= kN·µs = mN·s).  Forces are the magnitudes the walls exert. */
typedef struct hc_sample {
    int64_t step;
    double t_us;
    double kinetic_j;
    double potential_j;
    double total_j;
    double vmax_mm_us;          /* |v| of the fastest grain */
    int vmax_grain;             /* its number, 1-based */
    int contacts_grain_grain;   /* overlaps delta > 0 between grains */
    int contacts_grain_wall;    /* overlaps delta > 0 with the walls */
    double force_left, force_right;
    double impulse_left, impulse_right; /* Int_0^t F dt, summed every step */
} hc_sample;

/* Column names of hc_sample in order (without "step"), for CSV headers and
 * database columns.  *count receives 12. */
const char *const *hc_sample_columns(size_t *count);

typedef enum hc_stream {
    HC_STREAM_SERIES = 0,           /* the hc_sample rows */
    HC_STREAM_KE_DENSITY = 1,       /* n values: KE_i / E_total */
    HC_STREAM_GRAIN_VELOCITIES = 2, /* plan.n_grains values, mm/µs */
    HC_STREAM_LATE_VELOCITIES = 3,  /* n values, mm/µs */
    HC_STREAM_GRAIN_ENERGIES = 4    /* n values, J: KE_i + half of the PE of
                                       each contact the grain touches (wall
                                       contacts count whole) */
} hc_stream;

typedef struct hc_progress {
    int64_t step, steps_total;
    double t_us;
    double fraction;
    double steps_per_second;        /* over the run so far */
    double eta_seconds;
    double energy_rel_error;        /* at the last energy check */
    double max_rel_error;
} hc_progress;

struct hc_sim;

/* Where samples go.  Every callback returns 0 to go on; a non-zero return
 * from series/vector stops the run with HC_ESINK, from progress with
 * HC_ECANCELLED.  Callbacks may be NULL.  progress is called every
 * progress_every_steps steps (a fixed step count, so that call points are
 * deterministic) and after the last step; inside it the sim is at a step
 * boundary and may be checkpointed (hc_sim_checkpoint_save): everything up
 * to and including that step has been sent to the sink. */
typedef struct hc_sink {
    void *ctx;
    int (*series)(void *ctx, const hc_sample *s);
    int (*vector)(void *ctx, hc_stream stream, int64_t step, double t_us,
                  const double *values, size_t count);
    int (*progress)(void *ctx, struct hc_sim *sim, const hc_progress *p);
    int64_t progress_every_steps;   /* 0: the engine picks ~1e6 grain-steps */
} hc_sink;

/* Figures of a run, in results.json as dt_us, steps, energy.{initial_j,
 * max_rel_error, final_rel_error}, wall_seconds, ns_per_grain_step. */
typedef struct hc_run_summary {
    double dt_us;
    int64_t steps;               /* steps of the whole run */
    int64_t steps_done;          /* steps integrated so far */
    double t_end_us;             /* steps * dt */
    double initial_energy_j;
    double max_rel_error;        /* max |E - E0|/E0 over energy checks */
    double final_rel_error;
    double wall_seconds;         /* integration time in this process */
    double ns_per_grain_step;
    double tolerance;            /* the tolerance dt was chosen for, or 0 */
    double energy_guard;         /* a run whose error exceeds this fails */
    double t_contact_min_us;     /* natural time of the stiffest contact */
    int stiffest_contact;        /* its index, see system.h */
    char stiffest_contact_name[64];
    /* Intervals actually used, whole multiples of dt (0 = off). */
    double series_every_us, ke_density_every_us, grains_every_us,
        late_every_us, energies_every_us;
    /* The rates the analyses saw (0 = that stream fed no analysis). */
    double series_analysis_every_us, grains_analysis_every_us;
    double late_start_us;        /* first time of the late window */
    bool resumed;                /* started from a checkpoint */
    int integrator;              /* hc_integrator actually used */
    int precision;               /* hc_precision actually used */
    bool settings_chosen;        /* the tolerance rule chose integrator,
                                    precision and dt (the spec said auto) */
    double predicted_roundoff;   /* the rule's round-off estimate */
} hc_run_summary;

typedef struct hc_sim hc_sim;

/* The rule that turns a tolerance into a time step (documented in the
 * README and tested): dt = C * sqrt(tol) * t_c_min, with t_c_min the natural
 * time of the stiffest contact at the largest kick speed, then shortened so
 * that the series interval is a whole number of steps.  Returns the dt in
 * µs; fills *t_c_min_us and *stiffest (either may be NULL).  NaN (and
 * stiffest -1) when sys or spec is NULL, sys is not of spec's chain, or
 * tolerance is not a number > 0. */
double hc_dt_for_tolerance(const hc_system *sys, const hc_spec *spec,
                           double tolerance, double *t_c_min_us,
                           int *stiffest);

/* The same rule for another integrator: dt = c * tol^(1/q) * t_c_min with
 * that integrator's measured (c, q) (README, "Speed against accuracy");
 * Verlet gives exactly hc_dt_for_tolerance.  NaN for an unknown
 * integrator. */
double hc_dt_for_tolerance_with(const hc_system *sys, const hc_spec *spec,
                                int integrator, double tolerance,
                                double *t_c_min_us, int *stiffest);

/* What the tolerance rule settles for a spec. */
typedef struct hc_settings {
    int integrator;              /* hc_integrator */
    int precision;               /* hc_precision */
    double dt_us;
    int64_t steps;
    double t_contact_min_us;
    int stiffest;
    double predicted_roundoff;   /* relative energy error from rounding */
    double relative_cost;        /* steps x step cost, Verlet-double steps */
    bool chosen;                 /* the spec left something to the rule */
    bool meets_tolerance;        /* round-off within a tenth of it */
} hc_settings;

/* The tolerance rule: for a spec in tolerance mode, every integrator and
 * precision the spec leaves open ("auto") is tried; each integrator's dt
 * comes from its step rule (truncation within the tolerance), plain
 * precision is ruled out when its predicted round-off passes a tenth of
 * the tolerance, and the candidate with the fewest Verlet-equivalent
 * steps wins.  With a fixed dt_us, or both fields named, it reports the
 * given settings.  HC_OK, or HC_EINVAL for NULL or unusable input. */
int hc_choose_settings(const hc_system *sys, const hc_spec *spec,
                       hc_settings *out);

/* Create a run of a spec with a record plan.  Checks both first (the spec
 * with hc_spec_check; the plan's listed-grain count before any listed
 * grain is read, every listed grain, every interval finite and >= 0, the
 * late fraction in [0, 1]), then chooses dt and sets the initial state
 * (grains at rest, barely touching, kicks applied).  Returns NULL with err
 * filled (HC_EINVAL naming the field) on invalid input, HC_ENOMEM on
 * allocation failure. */
hc_sim *hc_sim_new(const hc_spec *spec, const hc_record_plan *plan,
                   hc_error *err);

/* Accepts NULL. */
void hc_sim_free(hc_sim *sim);

/* Overlaps below relative * (largest collision overlap at the kick speed)
 * count as no contact; the default is 1e-30, which keeps the solitary
 * wave's precursor out of the subnormal range (see sim.c).  For benchmarks
 * and tests: 0 switches the floor off.  Only before the first hc_sim_run;
 * HC_EINVAL otherwise or for relative outside [0, 1e-6]. */
int hc_sim_set_overlap_floor(hc_sim *sim, double relative);

/* Integrate to the end (or from a loaded checkpoint to the end), sending
 * samples to sink (which may be NULL).  Returns HC_OK, HC_ECANCELLED,
 * HC_ESINK, or HC_EUNSTABLE when the energy error passed the guard or a
 * value became non-finite; the message then names the stiffest contact and
 * a dt that would work.  May be called again after HC_ECANCELLED to go on
 * from where it stopped. */
int hc_sim_run(hc_sim *sim, const hc_sink *sink, hc_error *err);

/* Why the sample of stream (an hc_stream) at step is emitted: a mask of
 * HC_PURPOSE_STORE (a row of the stored stream) and HC_PURPOSE_ANALYSE
 * (the analyses' rate).  0 when neither clock fires there.  Sinks call it
 * from their callbacks to route a sample. */
#define HC_PURPOSE_STORE 1u
#define HC_PURPOSE_ANALYSE 2u
unsigned hc_sim_sample_purpose(const hc_sim *sim, int stream, int64_t step);

/* The stored series' vmax_mm_us is an envelope: the largest |v_max| of
 * every sample emitted since the previous stored row (the analyses' rate,
 * 1 µs by default), with the grain that had it, so a decimated series
 * keeps every spike of Fig. 3.  Feed every series sample in step order;
 * returns true when s is a stored row and then fills *out (s with the
 * envelope in vmax_mm_us/vmax_grain) and starts the next interval.  The
 * state is two numbers: a checkpoint saves it (hc_series_envelope is
 * plain data). */
typedef struct hc_series_envelope {
    double vmax_mm_us;          /* -1: nothing since the last stored row */
    int vmax_grain;
} hc_series_envelope;
void hc_series_envelope_init(hc_series_envelope *e);
bool hc_series_envelope_push(hc_series_envelope *e, const hc_sample *s,
                             bool stored, hc_sample *out);

/* Read-only views; valid until hc_sim_free. */
const hc_system *hc_sim_system(const hc_sim *sim);
const hc_run_summary *hc_sim_summary(const hc_sim *sim);
const hc_record_plan *hc_sim_plan(const hc_sim *sim);

/* Current state (0-based arrays of n): displacement from the initial
 * position in mm and velocity in mm/µs, synchronised to the current step. */
int hc_sim_state(const hc_sim *sim, double *u_mm, double *v_mm_us);

/* Checkpoints hold the full integrator state (bit for bit) plus a hash of
 * the spec and plan they belong to.  Resuming from one gives results
 * bit-identical to a run never interrupted. */
size_t hc_sim_checkpoint_size(const hc_sim *sim);
int hc_sim_checkpoint_save(const hc_sim *sim, void *buf, size_t size);
/* Restore into a sim created from the same spec and plan; HC_ECHECKPOINT
 * when the checkpoint belongs to another run or is damaged. */
int hc_sim_checkpoint_load(hc_sim *sim, const void *buf, size_t size,
                           hc_error *err);

#ifdef __cplusplus
}
#endif
#endif
