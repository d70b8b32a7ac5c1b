% STEP4_FIT  Lab step 4: fit k_s, c_s and the guide's friction to a track.
%   Uploads the sample Tracker export (or TRACKER_FILE) and fits the model's
%   suspension stiffness, viscous damping and Coulomb friction on the
%   sprung guide, starting from Table 1, with the track's rest offset and
%   release instant free too (held fixed they bias k_s). Prints the estimates with their
%   standard errors, the residuals and which damping model the data favour.
[~, fixtures] = qc_example_setup();
if ~exist('tracker_file', 'var') || isempty(tracker_file)
  tracker_file = fullfile(fixtures, 'sample_tracker_tab.txt');
end

track = qc_upload('', tracker_file, struct('test', 'free'));
start = struct('m_s', 1.6, 'm_u', 0.6, 'k_s', 200, 'c_s', 8, 'k_t', 10000);
fit = qc_fit('', track.id, start, {'k_s', 'c_s', 'f_c_s', 'offset', 't0'});

r = fit.result.fit;
fprintf('fit %s of track %s: %s\n', fit.id, track.id, r.stop_reason);
units = struct('k_s', 'N/m', 'c_s', 'N*s/m', 'f_c_s', 'N', 'offset', 'm', 't0', 's');
for k = 1:numel(r.names)
  name = r.names{k};
  e = r.estimates.(name);
  fprintf('  %-6s = %9.3f +- %.3f %s\n', name, e.value, e.std_error, units.(name));
end
fprintf('RMS residual %.2f mm before, %.2f mm after\n', 1000 * r.rms_before_m, 1000 * r.rms_after_m);
if isfield(fit.result, 'model_choice') && isstruct(fit.result.model_choice)
  choice = fit.result.model_choice;
  fields = fieldnames(choice);
  for k = 1:numel(fields)
    value = choice.(fields{k});
    if ischar(value)
      fprintf('model choice %s: %s\n', fields{k}, value);
    end
  end
end
fprintf('the fitted model is stored as run %s\n', fit.result.fitted_run);
