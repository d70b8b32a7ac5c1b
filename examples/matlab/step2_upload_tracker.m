% STEP2_UPLOAD_TRACKER  Lab step 2: upload a Tracker export, read its analysis.
%   Uploads the file in the variable TRACKER_FILE (set it before running
%   this script; default: the repository's sample export) as a free test
%   and prints what the server found: natural and damped frequency and
%   damping ratio by each method, and how the file was read.
[~, fixtures] = qc_example_setup();
if ~exist('tracker_file', 'var') || isempty(tracker_file)
  tracker_file = fullfile(fixtures, 'sample_tracker_tab.txt');
end

run = qc_upload('', tracker_file, struct('test', 'free', 'tags', struct('step', '2')));
if run.duplicate
  fprintf('this file was uploaded before: run %s\n', run.id);
else
  fprintf('stored as run %s (%s)\n', run.id, run.name);
end
fprintf('%d samples at %.1f Hz over %.2f s\n', run.n_samples, run.sample_rate_hz, run.duration_s);

free = run.analysis.z_s.free;
fprintf('natural frequency %.3f Hz, damped %.3f Hz, damping ratio %.3f (from %s)\n', ...
        free.natural_frequency_hz, free.damped_frequency_hz, free.damping_ratio, ...
        free.preferred_method);
fprintf('  log decrement:   f_d = %.3f Hz, zeta = %.3f over %d peaks\n', ...
        free.log_decrement.damped_frequency_hz, free.log_decrement.damping_ratio, ...
        free.log_decrement.peaks_used);
fprintf('  spectrum:        f_d = %.3f Hz, zeta = %.3f\n', ...
        free.spectral.damped_frequency_hz, free.spectral.damping_ratio);
fprintf('  damped sine fit: f_d = %.3f Hz, zeta = %.3f\n', ...
        free.damped_sine_fit.damped_frequency_hz, free.damped_sine_fit.damping_ratio);
if free.agreement.agree
  fprintf('the three methods agree\n');
else
  fprintf('the methods disagree: look at the track before trusting the numbers\n');
end
