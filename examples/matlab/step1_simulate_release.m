% STEP1_SIMULATE_RELEASE  Lab step 1: the model's release test.
%   Simulates the paper's bench (Table 1: m_s = 1.6 kg, m_u = 0.6 kg,
%   k_s = 200 N/m, c_s = 8 N*s/m, k_t = 10000 N/m) released 5 cm above its
%   rest position, prints the modal frequencies and plots both masses.
%   Start a server first (quartercar serve) and, in a class, set env
%   QUARTERCAR_TOKEN to your API token; QUARTERCAR_URL if it is not local.
qc_example_setup();

bench = struct('m_s', 1.6, 'm_u', 0.6, 'k_s', 200, 'c_s', 8, 'k_t', 10000);
release = struct('kind', 'release', 'displacement_m', 0.05);
run = qc_simulate('', bench, release, 5, 200);

body = run.analysis.modal.body;
hop = run.analysis.modal.wheel_hop;
fprintf('run %s: %d samples\n', run.id, run.n_samples);
fprintf('body mode:      f_n = %.3f Hz, damping ratio %.3f\n', body.f_natural_hz, body.damping_ratio);
fprintf('wheel-hop mode: f_n = %.2f Hz, damping ratio %.3f\n', hop.f_natural_hz, hop.damping_ratio);

s = run.samples;
[fig, target] = qc_example_figure('step1_release');
plot(s.t, 1000 * s.z_s, s.t, 1000 * s.z_u);
xlabel('t [s]');
ylabel('displacement from rest [mm]');
legend('sprung mass z_s', 'unsprung mass z_u');
title(sprintf('Release from 50 mm: body mode %.2f Hz', body.f_natural_hz));
grid on;
qc_example_save(fig, target);
