function [data, status] = qc_api(url, method, route, body, token, key)
% QC_API  Call any route of a quartercar server and decode its JSON answer.
%   DATA = QC_API(URL, METHOD, ROUTE) sends METHOD ('GET', 'POST', 'PUT',
%   'DELETE') to ROUTE (a path such as '/api/v1/runs/ID', with its query
%   already percent-encoded) of the server at URL.
%   DATA = QC_API(URL, METHOD, ROUTE, BODY) sends BODY as JSON: a struct or
%   cell is encoded with jsonencode, text is sent as it is.
%   DATA = QC_API(URL, METHOD, ROUTE, BODY, TOKEN) uses the API token TOKEN.
%   DATA = QC_API(URL, METHOD, ROUTE, BODY, TOKEN, KEY) sends KEY (1 to 255
%   visible ASCII characters but " \ and ,) as the request's Idempotency-Key:
%   a script that keeps its own key can repeat a submission after a crash and
%   get the job the first one queued. Without KEY a submission (POST of
%   /api/v1/simulations, /fits, /sweeps or /experiments) gets a fresh key,
%   which its retries keep.
%   [DATA, STATUS] = QC_API(...) also returns the HTTP status (200, 201, 202).
%
%   URL: the server address; '' or [] means env QUARTERCAR_URL, and when
%   that is unset too, http://127.0.0.1:8080.
%   TOKEN: an API token (qc_...); when absent or '', env QUARTERCAR_TOKEN;
%   when that is unset too, no Authorization header is sent.
%
%   Retries: 429 and 503 answers are sent again after the server's
%   Retry-After (up to 3 times, waits of at most 10 s); a submission is also
%   sent again, under the same key, when its connection fails.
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
  if nargin < 6
    key = '';
  end
  [base, token] = qc_config(url, token);
  content_type = 'application/json';
  [data, status] = qc_send(base, method, route, body, content_type, token, [], key);
end
