% STEP3_COMPARE_TRACK_MODEL  Lab step 3: the measured track against the model.
%   Uploads the sample Tracker export (or TRACKER_FILE), simulates the
%   Table 1 model released from the height the track starts at, and lets
%   the server compare them aligned at the release: it prints the
%   differences of frequency and damping and plots both traces.
[~, fixtures] = qc_example_setup();
if ~exist('tracker_file', 'var') || isempty(tracker_file)
  tracker_file = fullfile(fixtures, 'sample_tracker_tab.txt');
end

track = qc_upload('', tracker_file, struct('test', 'free'));
lift = track.analysis.z_s.free.initial_displacement_m;
bench = struct('m_s', 1.6, 'm_u', 0.6, 'k_s', 200, 'c_s', 8, 'k_t', 10000);
model = qc_simulate('', bench, struct('kind', 'release', 'displacement_m', lift), ...
                    track.duration_s, 200);

cmp = qc_compare('', {track.id, model.id});
runs = cmp.runs;
if iscell(runs), other = runs{2}; else, other = runs(2); end
fprintf('track %s against model %s (channel %s, aligned: %s)\n', track.id, model.id, ...
        cmp.channel, cmp.align);
fprintf('  %-14s %10s %10s %10s\n', 'quantity', 'track', 'model', 'model/track');
names = fieldnames(other.differences);
for k = 1:numel(names)
  d = other.differences.(names{k});
  fprintf('  %-14s %10.4g %10.4g %+9.1f %%\n', names{k}, d.reference, d.run, 100 * d.rel);
end

s_track = qc_samples('', track.id, {'t', 'z_s'});
rest = track.analysis.z_s.rest_value_m;
[fig, target] = qc_example_figure('step3_compare');
plot(s_track.t, 1000 * (s_track.z_s - rest), '.', model.samples.t, 1000 * model.samples.z_s, '-');
xlabel('t [s]');
ylabel('z_s from rest [mm]');
legend('Tracker', 'model (Table 1)');
title('Release test: track and model');
grid on;
qc_example_save(fig, target);
