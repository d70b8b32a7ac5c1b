function [data, status] = qc_api(url, method, route, body, token)
% QC_API  Call any route of a quartercar server and decode its JSON answer.
%   DATA = QC_API(URL, METHOD, ROUTE) sends METHOD ('GET', 'POST', 'PUT',
%   'DELETE') to ROUTE (a path such as '/api/v1/runs/ID', with its query
%   already percent-encoded) of the server at URL.
%   DATA = QC_API(URL, METHOD, ROUTE, BODY) sends BODY as JSON: a struct or
%   cell is encoded with jsonencode, text is sent as it is.
%   DATA = QC_API(URL, METHOD, ROUTE, BODY, TOKEN) uses the API token TOKEN.
%   [DATA, STATUS] = QC_API(...) also returns the HTTP status (200, 201, 202).
%
%   URL: the server address; '' or [] means env QUARTERCAR_URL, and when
%   that is unset too, http://127.0.0.1:8080.
%   TOKEN: an API token (qc_...); when absent or '', env QUARTERCAR_TOKEN;
%   when that is unset too, no Authorization header is sent.
%
%   Errors: a status of 400 or more raises an error. When the server
%   answers a problem document its identifier is quartercar:<code> (for
%   example quartercar:invalid_parameters, quartercar:unauthenticated) and
%   its message holds the status, code, detail and pointer; other failing
%   answers give quartercar:http_<status>, and an unreachable server
%   quartercar:connection.
%
%   Example:
%     run = qc_api('', 'GET', '/api/v1/runs/0123abcd');
%
%   See also QC_SIMULATE, QC_UPLOAD, QC_SAMPLES, QC_COMPARE, QC_FIT.
  if nargin < 4
    body = [];
  end
  if nargin < 5
    token = '';
  end
  [base, token] = qc_config(url, token);
  content_type = 'application/json';
  [data, status] = qc_send(base, method, route, body, content_type, token);
end
