function fit = qc_fit(url, experiment_id, model, free, token)
% QC_FIT  Fit the model to an experiment's track on the server.
%   FIT = QC_FIT(URL, EXPERIMENT_ID, MODEL, FREE) fits the parameters named
%   in FREE to the track of experiment run EXPERIMENT_ID and returns the
%   finished fit. MODEL is a parameter struct (m_s, m_u, k_s, c_s, k_t, and
%   optionally c_t, f_c_s, f_c_u, ...): the start values of the free
%   parameters and the values of the others. FREE is a cell of names
%   ({'k_s', 'c_s', 'f_c_s'}) or one comma-separated text; the names are
%   m_s m_u k_s c_s k_t c_t f_c_s f_c_u offset offset_u t0 z0.
%   FIT = QC_FIT(..., TOKEN) uses the API token TOKEN.
%
%   The fit is queued with POST /api/v1/fits?wait=30 and, if not done by
%   then, followed at /api/v1/fits/{id} for at most 180 s more
%   (quartercar:timeout after that). FIT is the server's view: id, status
%   and result, which holds the fitted values with standard errors, the RMS
%   residuals before and after, the model-choice table and the id of the
%   simulated run of the fitted model.
%
%   URL: the server address; '' or [] means env QUARTERCAR_URL, and when
%   that is unset too, http://127.0.0.1:8080.
%   TOKEN: an API token (qc_...); when absent or '', env QUARTERCAR_TOKEN;
%   when that is unset too, no Authorization header is sent.
%   Errors carry the identifier quartercar:<code> of the server's problem
%   document (see QC_API); a fit that ends failed or cancelled gives
%   quartercar:fit_failed.
%
%   Example:
%     model = struct('m_s', 1.6, 'm_u', 0.6, 'k_s', 200, 'c_s', 8, 'k_t', 1e4);
%     fit = qc_fit('', track.id, model, {'k_s', 'c_s', 'f_c_s'});
%
%   See also QC_UPLOAD, QC_COMPARE, QC_API.
  if nargin < 4
    error('quartercar:usage', 'usage: qc_fit(url, experiment_id, model, free[, token])');
  end
  if nargin < 5
    token = '';
  end
  [base, token] = qc_config(url, token);
  if ischar(free)
    free = strtrim(strsplit(free, ','));
  end
  request = struct();
  request.experiment = experiment_id;
  request.model = model;
  request.free = free(:)';
  fit = qc_send(base, 'POST', '/api/v1/fits?wait=30', request, '', token);
  route = ['/api/v1/fits/' qc_urlencode(fit.id)];
  fit = qc_wait_job(base, route, fit, token, 180);
  if ~strcmp(fit.status, 'succeeded')
    reason = '';
    if isfield(fit, 'error') && ischar(fit.error)
      reason = fit.error;
    end
    error('quartercar:fit_failed', 'quartercar: fit %s %s: %s', fit.id, fit.status, reason);
  end
end
