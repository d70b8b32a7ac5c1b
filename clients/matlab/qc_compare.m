function cmp = qc_compare(url, ids, token)
% QC_COMPARE  Compare runs (tracks and models) on the server.
%   CMP = QC_COMPARE(URL, IDS) compares the runs IDS, a cell of 2 to 8 run
%   ids; the first is the reference. By default the channel z_s is
%   compared, with the runs aligned at their release.
%   CMP = QC_COMPARE(URL, REQUEST) sends a full request struct instead:
%   fields runs (cell of ids) and optionally channel, reference, align
%   ('auto' or 'none') and points (display points per series).
%   CMP = QC_COMPARE(..., TOKEN) uses the API token TOKEN.
%
%   CMP is the server's answer: channel, unit, reference, align, grid,
%   spectra and runs, one entry per run (a struct array, or a cell when the
%   entries differ in fields) with name, kind, differences (of
%   frequency_hz, damping_ratio, ... from the reference), series (the
%   aligned trace) and residual (run minus reference).
%
%   URL: the server address; '' or [] means env QUARTERCAR_URL, and when
%   that is unset too, http://127.0.0.1:8080.
%   TOKEN: an API token (qc_...); when absent or '', env QUARTERCAR_TOKEN;
%   when that is unset too, no Authorization header is sent.
%   Errors carry the identifier quartercar:<code> of the server's problem
%   document (see QC_API).
%
%   Example:
%     cmp = qc_compare('', {track.id, model.id});
%
%   See also QC_SIMULATE, QC_UPLOAD, QC_FIT.
  if nargin < 2
    error('quartercar:usage', 'usage: qc_compare(url, ids[, token])');
  end
  if nargin < 3
    token = '';
  end
  [base, token] = qc_config(url, token);
  if isstruct(ids)
    request = ids;
  else
    if ischar(ids)
      ids = strsplit(ids, ',');
    end
    request = struct();
    request.runs = ids(:)';
  end
  if isfield(request, 'runs') && ischar(request.runs)
    request.runs = strsplit(request.runs, ',');
  end
  cmp = qc_send(base, 'POST', '/api/v1/compare', request, '', token);
end
