//! A saved controller as one self-contained C99 file for a robot: the input
//! normalisation, the membership functions, the 24 rules' consequents (each rule's greedy
//! candidate, or the least-squares consequent), Eq. 3's output, goal seeking and the
//! subsumption switch, behind one function:
//!
//! ```c
//! double sfsl_rotation(const double ir[8], double theta_deg);
//! ```
//!
//! It computes [`SavedController::rotation`] operation for operation (the same IEEE
//! arithmetic in the same order), so the two agree to rounding; a test compiles it
//! with the system's C compiler and checks 100,000 random inputs and the edge cases.
//! No allocation, no header, no library function: it builds for a Webots
//! controller and for the e-puck's firmware alike. A tie between a rule's best
//! candidates goes to the one nearest 0° ([`crate::experiment::saved::robot_pick`]).

use super::literal;
use crate::control::fuzzy::{N_RULES, describe_rule};
use crate::experiment::SavedController;

/// The C source of `saved`; `from` names the controller file in the header comment.
pub fn source(saved: &SavedController, from: &str) -> String {
    let s = &saved.controller;
    let q = saved.robot_consequents();
    let mut rules = String::new();
    for (i, v) in q.iter().enumerate() {
        let comma = if i + 1 < N_RULES { "," } else { "" };
        let rule = describe_rule(i).replace('θ', "theta");
        rules.push_str(&format!("    {}{comma} /* rule {:>2}: {rule} */\n", literal(*v), i + 1));
    }
    let ldi = saved.ldi.map_or_else(|| "learning not finished".to_string(), |l| format!("LDI {l}"));
    let what = if saved.worths.is_some() {
        "each rule's greedy candidate (ties: the one nearest 0 degrees)"
    } else {
        "the least-squares consequents"
    };
    format!(
        r#"/* SFSL obstacle-avoidance controller for an e-puck, written by sfsl {version}.
 *
 * From {from}: method {method}, seed {seed}, {ldi}, {steps} learning steps,
 * trained in arena "{arena}" (file hash {arena_hash}), configuration hash {config_hash}.
 *
 * C99, self-contained: no allocation, no header, no library call. Declare
 *
 *     double sfsl_rotation(const double ir[8], double theta_deg);
 *
 * where ir[0..7] are the proximity sensors ps0..ps7 on the model's scale (0 = nothing
 * within 5 cm .. 3500 = touching; Webots' e-puck reads 0..4095: multiply by 3500/4095),
 * and theta_deg is the goal's bearing from the heading in degrees, positive when the goal
 * is to the right (clockwise), within [-180, 180]. It returns the rotation to make in
 * place before the next 1 cm step forward: degrees, positive clockwise, within [-45, 45].
 * Readings outside 0..3500 are clamped and a reading that is not a number counts as 0.
 *
 * When no sensor group (front = max(ps0, ps7), right = max(ps1, ps2),
 * left = max(ps5, ps6)) reaches SFSL_DETECT, the robot seeks the goal (theta clamped
 * to +-SFSL_SEEK_MAX); otherwise the 24 fuzzy rules fire and the rotation is
 * sum_i mu_i q_i (Eq. 3), q_i being {what}.
 * Do not build with -ffast-math: the checks for numbers rely on IEEE arithmetic.
 */

#define SFSL_N_RULES 24
#define SFSL_MAX_FIRING 16

static const double SFSL_DETECT = {detect};
static const double SFSL_SEEK_MAX = {seek};
static const double SFSL_FAILURE_N = {failure_n};
static const double SFSL_NEAR_FULL = {near_full};

/* Rule i (1-based) = 1 + 8 t + 4 f + 2 r + l, with t in (theta Neg, Zero, Pos) and
 * f, r, l in (Far, Near) for front, right and left. */
static const double SFSL_CONSEQUENT[SFSL_N_RULES] = {{
{rules}}};

static double sfsl_clamp(double x, double lo, double hi)
{{
    return x < lo ? lo : (x > hi ? hi : x);
}}

static double sfsl_max(double a, double b)
{{
    return a > b ? a : b;
}}

/* Whether x is a finite number: false for NaN and the infinities. */
static int sfsl_finite(double x)
{{
    return x - x == 0.0;
}}

/* Near(x) = min(1, x / near_full); Far = 1 - Near. */
static void sfsl_near_far(double x, double m[2])
{{
    double n = sfsl_clamp(x / SFSL_NEAR_FULL, 0.0, 1.0);
    m[0] = 1.0 - n;
    m[1] = n;
}}

double sfsl_rotation(const double ir[8], double theta_deg);

double sfsl_rotation(const double ir[8], double theta_deg)
{{
    double ps[8], front, right, left, theta, x;
    double mt[3], mf[2], mr[2], ml[2], mu[SFSL_MAX_FIRING];
    double sum = 0.0, out = 0.0;
    int rule[SFSL_MAX_FIRING];
    int i, n = 0, t, f, r, l;

    for (i = 0; i < 8; i++) {{
        ps[i] = sfsl_finite(ir[i]) ? sfsl_clamp(ir[i], 0.0, 3500.0) : 0.0;
    }}
    front = sfsl_max(ps[0], ps[7]);
    right = sfsl_max(ps[1], ps[2]);
    left = sfsl_max(ps[5], ps[6]);
    theta = sfsl_finite(theta_deg) ? sfsl_clamp(theta_deg, -180.0, 180.0) : 0.0;

    /* Subsumption: nothing sensed, seek the goal. */
    if (!(left >= SFSL_DETECT || front >= SFSL_DETECT || right >= SFSL_DETECT)) {{
        return sfsl_clamp(theta, -SFSL_SEEK_MAX, SFSL_SEEK_MAX);
    }}

    /* Inputs normalised to the failure threshold, membership degrees. */
    sfsl_near_far(sfsl_clamp(4.0 * left / SFSL_FAILURE_N, 0.0, 1.0), ml);
    sfsl_near_far(sfsl_clamp(front / SFSL_FAILURE_N, 0.0, 1.0), mf);
    sfsl_near_far(sfsl_clamp(4.0 * right / SFSL_FAILURE_N, 0.0, 1.0), mr);
    x = sfsl_clamp(sfsl_clamp(theta / 180.0, -1.0, 1.0), -1.0, 1.0);
    mt[0] = sfsl_max(-x, 0.0);
    mt[1] = 1.0 - (x < 0.0 ? -x : x);
    mt[2] = sfsl_max(x, 0.0);

    /* The firing rules (product t-norm), normalised to sum to 1. */
    for (t = 0; t < 3; t++) {{
        if (mt[t] <= 0.0) continue;
        for (f = 0; f < 2; f++) {{
            if (mf[f] <= 0.0) continue;
            for (r = 0; r < 2; r++) {{
                if (mr[r] <= 0.0) continue;
                for (l = 0; l < 2; l++) {{
                    double m = mt[t] * mf[f] * mr[r] * ml[l];
                    if (m > 0.0 && n < SFSL_MAX_FIRING) {{
                        rule[n] = 8 * t + 4 * f + 2 * r + l;
                        mu[n] = m;
                        n++;
                        sum += m;
                    }}
                }}
            }}
        }}
    }}
    if (sum > 0.0) {{
        for (i = 0; i < n; i++) mu[i] /= sum;
    }}

    /* Eq. 3: the weighted consequents. */
    for (i = 0; i < n; i++) out += mu[i] * SFSL_CONSEQUENT[rule[i]];
    return sfsl_clamp(out, -45.0, 45.0);
}}
"#,
        version = env!("CARGO_PKG_VERSION"),
        method = saved.method,
        seed = saved.seed,
        steps = saved.learning_steps,
        arena = comment_text(&saved.train_arena.name),
        arena_hash = saved.train_arena.hash,
        config_hash = saved.config_hash,
        from = comment_text(from),
        detect = literal(s.detect_threshold),
        seek = literal(s.seek_max_turn_deg),
        failure_n = literal(s.failure_n),
        near_full = literal(s.near_full),
    )
}

/// Text that is safe inside a C comment: printable ASCII, no comment end, no trigraph.
fn comment_text(s: &str) -> String {
    let ascii: String = s.chars().map(|c| if (' '..='~').contains(&c) { c } else { '?' }).collect();
    ascii.replace("*/", "* /").replace("??", "?-?")
}
