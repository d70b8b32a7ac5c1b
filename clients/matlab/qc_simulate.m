function run = qc_simulate(url, params, excitation, duration_s, sample_rate_hz, token)
% QC_SIMULATE  Simulate the 2-DOF quarter-car model on the server.
%   RUN = QC_SIMULATE(URL, PARAMS, EXCITATION, DURATION_S, SAMPLE_RATE_HZ)
%   asks the server at URL to simulate the model with the parameters PARAMS
%   under the road input EXCITATION for DURATION_S seconds, sampled at
%   SAMPLE_RATE_HZ, and returns the stored run with its samples.
%   RUN = QC_SIMULATE(..., TOKEN) uses the API token TOKEN.
%
%   PARAMS: struct with m_s, m_u [kg], k_s, k_t [N/m], c_s and optionally
%   c_t [N*s/m]; optional nonlinear terms f_c_s, f_c_u [N], lift_off.
%   EXCITATION: struct with a `kind` (none, release, step, harmonic, cam,
%   chirp, bump, road, profile) and that kind's fields, e.g.
%   struct('kind', 'release', 'displacement_m', 0.05) for the release test.
%
%   RUN is the server's run (id, name, status, params, analysis, ...) with
%   one more field, RUN.samples: a struct of column vectors by channel
%   name (t, z_r, z_s, z_u, v_s, v_u, a_s, a_u, travel, tire_force).
%   The request waits up to 30 s on the server, then polls the run for at
%   most 120 s more.
%
%   URL: the server address; '' or [] means env QUARTERCAR_URL, and when
%   that is unset too, http://127.0.0.1:8080.
%   TOKEN: an API token (qc_...); when absent or '', env QUARTERCAR_TOKEN;
%   when that is unset too, no Authorization header is sent.
%   Errors carry the identifier quartercar:<code> of the server's problem
%   document (see QC_API); a failed simulation gives quartercar:run_failed.
%
%   Example (the paper's bench, Table 1):
%     p = struct('m_s', 1.6, 'm_u', 0.6, 'k_s', 200, 'c_s', 8, 'k_t', 1e4);
%     run = qc_simulate('', p, struct('kind', 'release', 'displacement_m', 0.05), 5, 200);
%     plot(run.samples.t, run.samples.z_s)
%
%   See also QC_SAMPLES, QC_COMPARE, QC_API.
  if nargin < 5
    error('quartercar:usage', ...
          'usage: qc_simulate(url, params, excitation, duration_s, sample_rate_hz[, token])');
  end
  if nargin < 6
    token = '';
  end
  if ~isstruct(params) || ~isstruct(excitation)
    error('quartercar:usage', 'qc_simulate: PARAMS and EXCITATION must be structs');
  end
  [base, token] = qc_config(url, token);
  request = struct();
  request.params = params;
  request.excitation = excitation;
  request.duration_s = duration_s;
  request.sample_rate_hz = sample_rate_hz;
  run = qc_send(base, 'POST', '/api/v1/simulations?wait=30', request, '', token);
  route = ['/api/v1/runs/' qc_urlencode(run.id)];
  run = qc_wait_job(base, route, run, token, 120);
  if ~strcmp(run.status, 'succeeded')
    reason = '';
    if isfield(run, 'error') && ischar(run.error)
      reason = run.error;
    end
    error('quartercar:run_failed', 'quartercar: simulation %s %s: %s', ...
          run.id, run.status, reason);
  end
  run.samples = qc_samples(base, run.id, {}, token);
end
