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

use super::{c_comment, literal};
use crate::control::MAX_ROTATION_DEG;
use crate::control::fuzzy::{INPUTS, Input, MAX_FIRING, N_INPUTS, N_RULES, STRIDES, Source, Terms, describe_rule};
use crate::experiment::SavedController;
use crate::sim::ir::{GROUPS, IR_MAX};

/// An input's name as a C identifier ("θ" is "theta").
fn ident(input: &Input) -> String {
    input.name.replace('θ', "theta")
}

/// The C of Eq. 7's groups, each the largest of its sensors.
fn groups_code() -> String {
    let mut out = String::new();
    for g in &GROUPS {
        let mut e = format!("ps[{}]", g.sensors[0]);
        for i in &g.sensors[1..] {
            e = format!("sfsl_max({e}, ps[{i}])");
        }
        out.push_str(&format!("    {} = {e};\n", g.name));
    }
    out
}

/// The C of each input's normalisation and memberships, into `m_NAME`.
fn inputs_code() -> String {
    let mut out = String::new();
    for input in &INPUTS {
        let m = format!("m_{}", ident(input));
        let x = match input.source {
            Source::Group { group, gain } => {
                format!("sfsl_clamp({} * {} / SFSL_FAILURE_N, 0.0, 1.0)", literal(gain), GROUPS[group].name)
            }
            Source::Theta => "sfsl_clamp(theta / 180.0, -1.0, 1.0)".to_string(),
        };
        match input.terms {
            Terms::NearFar => out.push_str(&format!("    sfsl_near_far({x}, {m});\n")),
            Terms::Triangles => out.push_str(&format!("    sfsl_triangles({x}, {m});\n")),
        }
    }
    out
}

/// The C of the grid's loops: every rule whose inputs' terms all have a membership
/// above zero, in rule order, its strength the product taken input by input.
fn rules_code() -> String {
    let mut out = String::new();
    let mut pad = String::from("    ");
    for (k, input) in INPUTS.iter().enumerate() {
        let m = format!("m_{}", ident(input));
        out.push_str(&format!("{pad}for (i[{k}] = 0; i[{k}] < {}; i[{k}]++) {{\n", input.terms.count()));
        out.push_str(&format!("{pad}    if ({m}[i[{k}]] <= 0.0) continue;\n"));
        pad.push_str("    ");
    }
    let product: Vec<String> = INPUTS.iter().enumerate().map(|(k, p)| format!("m_{}[i[{k}]]", ident(p))).collect();
    let index: Vec<String> = STRIDES.iter().enumerate().map(|(k, s)| format!("{s} * i[{k}]")).collect();
    out.push_str(&format!("{pad}double m = {};\n", product.join(" * ")));
    out.push_str(&format!("{pad}if (m > 0.0 && n < SFSL_MAX_FIRING) {{\n"));
    out.push_str(&format!("{pad}    rule[n] = {};\n", index.join(" + ")));
    out.push_str(&format!("{pad}    mu[n] = m;\n{pad}    n++;\n{pad}    sum += m;\n{pad}}}\n"));
    for _ in 0..N_INPUTS {
        pad.truncate(pad.len() - 4);
        out.push_str(&format!("{pad}}}\n"));
    }
    out
}

/// The rule numbering in words, for the header: "1 + 8 theta + 4 front + ..., with
/// theta in (Neg, Zero, Pos), ...".
fn numbering_comment() -> String {
    let sum: Vec<String> = INPUTS.iter().zip(STRIDES).map(|(p, s)| format!("{s} {}", ident(p))).collect();
    let terms: Vec<String> =
        INPUTS.iter().map(|p| format!("{} in ({})", ident(p), p.terms.names().join(", "))).collect();
    format!("Rule i (1-based) = 1 + {}, each the index of the input's term:\n * {}.", sum.join(" + "), terms.join(", "))
}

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
    let group_words: Vec<String> = GROUPS
        .iter()
        .map(|g| {
            let ps: Vec<String> = g.sensors.iter().map(|i| format!("ps{i}")).collect();
            format!("{} = max({})", g.name, ps.join(", "))
        })
        .collect();
    let names: Vec<&str> = GROUPS.iter().map(|g| g.name).collect();
    let sensed: Vec<String> = names.iter().map(|g| format!("{g} >= SFSL_DETECT")).collect();
    let memberships: Vec<String> = INPUTS.iter().map(|p| format!("m_{}[{}]", ident(p), p.terms.count())).collect();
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
 * within 5 cm .. {ir_max} = touching; Webots' e-puck reads 0..4095: multiply by {ir_max}/4095),
 * and theta_deg is the goal's bearing from the heading in degrees, positive when the goal
 * is to the right (clockwise), within [-180, 180]. It returns the rotation to make in
 * place before the next 1 cm step forward: degrees, positive clockwise, within
 * [-{max_rot}, {max_rot}]. Readings outside 0..{ir_max} are clamped and a reading that is not a
 * number counts as 0.
 *
 * The sensor groups of Eq. 7:
 *     {group_words}.
 * When none reaches SFSL_DETECT, the robot seeks the goal (theta clamped to
 * +-SFSL_SEEK_MAX); otherwise the {n_rules} fuzzy rules fire and the rotation is
 * sum_i mu_i q_i (Eq. 3), q_i being {what}.
 * Do not build with -ffast-math: the checks for numbers rely on IEEE arithmetic.
 */

#define SFSL_N_RULES {n_rules}
#define SFSL_MAX_FIRING {max_firing}

static const double SFSL_DETECT = {detect};
static const double SFSL_SEEK_MAX = {seek};
static const double SFSL_FAILURE_N = {failure_n};
static const double SFSL_NEAR_FULL = {near_full};
static const double SFSL_IR_MAX = {ir_max_lit};
static const double SFSL_MAX_ROTATION = {max_rot_lit};

/* {numbering} */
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

/* Neg, Zero, Pos: triangles centred at -1, 0, 1 with half-width 1. */
static void sfsl_triangles(double x, double m[3])
{{
    x = sfsl_clamp(x, -1.0, 1.0);
    m[0] = sfsl_max(-x, 0.0);
    m[1] = 1.0 - (x < 0.0 ? -x : x);
    m[2] = sfsl_max(x, 0.0);
}}

double sfsl_rotation(const double ir[8], double theta_deg);

double sfsl_rotation(const double ir[8], double theta_deg)
{{
    double ps[8], {group_vars}, theta;
    double {memberships}, mu[SFSL_MAX_FIRING];
    double sum = 0.0, out = 0.0;
    int rule[SFSL_MAX_FIRING], i[{n_inputs}];
    int k, n = 0;

    for (k = 0; k < 8; k++) {{
        ps[k] = sfsl_finite(ir[k]) ? sfsl_clamp(ir[k], 0.0, SFSL_IR_MAX) : 0.0;
    }}
{groups}    theta = sfsl_finite(theta_deg) ? sfsl_clamp(theta_deg, -180.0, 180.0) : 0.0;

    /* Subsumption: nothing sensed, seek the goal. */
    if (!({sensed})) {{
        return sfsl_clamp(theta, -SFSL_SEEK_MAX, SFSL_SEEK_MAX);
    }}

    /* Inputs normalised (the groups to the failure threshold), membership degrees. */
{inputs}
    /* The firing rules (product t-norm), normalised to sum to 1. */
{loops}    if (sum > 0.0) {{
        for (k = 0; k < n; k++) mu[k] /= sum;
    }}

    /* Eq. 3: the weighted consequents. */
    for (k = 0; k < n; k++) out += mu[k] * SFSL_CONSEQUENT[rule[k]];
    return sfsl_clamp(out, -SFSL_MAX_ROTATION, SFSL_MAX_ROTATION);
}}
"#,
        version = env!("CARGO_PKG_VERSION"),
        method = saved.method,
        seed = saved.seed,
        steps = saved.learning_steps,
        arena = c_comment(&saved.train_arena.name),
        arena_hash = c_comment(&saved.train_arena.hash),
        config_hash = c_comment(&saved.config_hash),
        from = c_comment(from),
        detect = literal(s.detect_threshold),
        seek = literal(s.seek_max_turn_deg),
        failure_n = literal(s.failure_n),
        near_full = literal(s.near_full),
        ir_max = IR_MAX,
        ir_max_lit = literal(IR_MAX),
        max_rot = MAX_ROTATION_DEG,
        max_rot_lit = literal(MAX_ROTATION_DEG),
        group_words = group_words.join(", "),
        n_rules = N_RULES,
        max_firing = MAX_FIRING,
        n_inputs = N_INPUTS,
        numbering = numbering_comment(),
        group_vars = names.join(", "),
        memberships = memberships.join(", "),
        groups = groups_code(),
        sensed = sensed.join(" || "),
        inputs = inputs_code(),
        loops = rules_code(),
    )
}
