// The rows of an analysis table, shared by the run page and the upload preview.

import { num, t, tValue } from "./common.js";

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
  if (a.error) return [[t("analysis.analysis"), a.error.message, ""]];
  const rows = [
    [t("analysis.test"), tValue("test", a.test), ""],
    [t("analysis.rest"), length(a.rest_value_m, a.summary.peak_to_peak_m, 5), "m"],
    [t("analysis.segment"), `${num(a.segment.start_s)} – ${num(a.segment.end_s)}`, "s"],
    [t("analysis.peak"), a.spectrum.peak ? num(a.spectrum.peak.frequency_hz, 5) : "–", "Hz"],
    [t("analysis.peakToPeak"), num(a.summary.peak_to_peak_m), "m"],
    [t("analysis.rms"), num(a.summary.rms_m), "m"],
  ];
  if (a.free) {
    const f = a.free;
    rows.push([t("analysis.naturalFrequency"), num(f.natural_frequency_hz, 5), "Hz"]);
    rows.push([t("analysis.dampedFrequency"), num(f.damped_frequency_hz, 5), "Hz"]);
    rows.push([t("analysis.dampingRatio"), num(f.damping_ratio, 4), ""]);
    if (f.preferred_method) rows.push([t("analysis.preferred"), tValue("method", f.preferred_method), ""]);
    if (f.log_decrement) rows.push([t("analysis.logDecrement"), `${num(f.log_decrement.natural_frequency_hz, 5)}, ${num(f.log_decrement.damping_ratio, 4)} ± ${num(f.log_decrement.damping_ratio_se, 2)}`, "Hz, –"]);
    if (f.spectral) rows.push([t("analysis.spectral"), `${num(f.spectral.natural_frequency_hz, 5)}, ${num(f.spectral.damping_ratio, 4)} ± ${num(f.spectral.damping_ratio_se, 2)}`, "Hz, –"]);
    if (f.damped_sine_fit) {
      const s = f.damped_sine_fit;
      rows.push([t("analysis.fitFrequency"), `${num(s.natural_frequency_hz, 5)} ± ${num(s.natural_frequency_se_hz, 2)}`, "Hz"]);
      rows.push([t("analysis.fitDamping"), `${num(s.damping_ratio, 4)} ± ${num(s.damping_ratio_se, 2)}`, ""]);
      rows.push([t("analysis.fitResidual"), num(s.residual_rms_m, 3), "m"]);
    }
    if (f.agreement) rows.push([t("analysis.agree"), f.agreement.agree ? t("common.yes") : t("common.no"), ""]);
    if (f.decay) rows.push([t("analysis.decay"), tValue("decay", f.decay.better_fit), f.decay.friction_force_n ? `F_c ≈ ${num(f.decay.friction_force_n, 3)} N` : ""]);
  }
  if (a.forced) {
    const f = a.forced;
    rows.push([t("analysis.excitationFrequency"), num(f.frequency_hz, 5), "Hz"]);
    rows.push([t("analysis.steadyAmplitude"), num(f.amplitude_m), "m"]);
    rows.push([t("analysis.phase"), num(f.phase_deg), "°"]);
    if (f.amplitude_ratio !== null && f.amplitude_ratio !== undefined) rows.push([t("analysis.amplitudeRatio"), num(f.amplitude_ratio), ""]);
  }
  if (a.summary.overshoot) rows.push([t("analysis.overshoot"), num(a.summary.overshoot.fraction, 3), ""]);
  if (a.summary.settling_time_s !== null && a.summary.settling_time_s !== undefined) rows.push([t("analysis.settling"), num(a.summary.settling_time_s), "s"]);
  return rows;
}
