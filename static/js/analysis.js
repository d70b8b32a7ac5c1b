// The rows of an analysis table, shared by the run page and the upload preview.

import { num } from "./common.js";

// A length [m] of a signal whose peak-to-peak range is `range` [m], printed as 0 when it
// is zero within the run's precision: below 1 nm (far finer than any track, and well above
// the round-off left in a simulated equilibrium, such as a rest value of 3.6e-12 m) or below
// a millionth of the range.
function length(value, range, digits) {
  const zero = Math.max(1e-9, 1e-6 * Math.abs(range || 0));
  return num(Math.abs(value) < zero ? 0 : value, digits);
}

/// [label, value, unit] rows of one channel's analysis.
export function analysisRows(a) {
  if (!a) return [];
  if (a.error) return [["analysis", a.error.message, ""]];
  const rows = [
    ["test", a.test, ""],
    ["rest value", length(a.rest_value_m, a.summary.peak_to_peak_m, 5), "m"],
    ["analysed segment", `${num(a.segment.start_s)} – ${num(a.segment.end_s)}`, "s"],
    ["spectral peak", a.spectrum.peak ? num(a.spectrum.peak.frequency_hz, 5) : "–", "Hz"],
    ["peak to peak", num(a.summary.peak_to_peak_m), "m"],
    ["RMS", num(a.summary.rms_m), "m"],
  ];
  if (a.free) {
    const f = a.free;
    rows.push(["natural frequency f_n", num(f.natural_frequency_hz, 5), "Hz"]);
    rows.push(["damped frequency f_d", num(f.damped_frequency_hz, 5), "Hz"]);
    rows.push(["damping ratio ζ", num(f.damping_ratio, 4), ""]);
    if (f.preferred_method) rows.push(["preferred estimate", f.preferred_method.replaceAll("_", " "), ""]);
    if (f.log_decrement) rows.push(["log decrement: f_n, ζ ± σ", `${num(f.log_decrement.natural_frequency_hz, 5)}, ${num(f.log_decrement.damping_ratio, 4)} ± ${num(f.log_decrement.damping_ratio_se, 2)}`, "Hz, –"]);
    if (f.spectral) rows.push(["spectral: f_n, ζ ± σ", `${num(f.spectral.natural_frequency_hz, 5)}, ${num(f.spectral.damping_ratio, 4)} ± ${num(f.spectral.damping_ratio_se, 2)}`, "Hz, –"]);
    if (f.damped_sine_fit) {
      const s = f.damped_sine_fit;
      rows.push(["damped-sine fit: f_n ± σ", `${num(s.natural_frequency_hz, 5)} ± ${num(s.natural_frequency_se_hz, 2)}`, "Hz"]);
      rows.push(["damped-sine fit: ζ ± σ", `${num(s.damping_ratio, 4)} ± ${num(s.damping_ratio_se, 2)}`, ""]);
      rows.push(["fit residual RMS", num(s.residual_rms_m, 3), "m"]);
    }
    if (f.agreement) rows.push(["methods agree", f.agreement.agree ? "yes" : "no", ""]);
    if (f.decay) rows.push(["decay", f.decay.better_fit, f.decay.friction_force_n ? `F_c ≈ ${num(f.decay.friction_force_n, 3)} N` : ""]);
  }
  if (a.forced) {
    const f = a.forced;
    rows.push(["excitation frequency", num(f.frequency_hz, 5), "Hz"]);
    rows.push(["steady amplitude", num(f.amplitude_m), "m"]);
    rows.push(["phase", num(f.phase_deg), "°"]);
    if (f.amplitude_ratio !== null && f.amplitude_ratio !== undefined) rows.push(["amplitude ratio |z/z_r|", num(f.amplitude_ratio), ""]);
  }
  if (a.summary.overshoot) rows.push(["overshoot", num(a.summary.overshoot.fraction, 3), ""]);
  if (a.summary.settling_time_s !== null && a.summary.settling_time_s !== undefined) rows.push(["settling time (2 %)", num(a.summary.settling_time_s), "s"]);
  return rows;
}
