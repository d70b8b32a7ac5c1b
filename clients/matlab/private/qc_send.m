function [data, status, text] = qc_send(base, method, route, body, content_type, token, timeout_s, key)
% QC_SEND  Send a request to the server and decode its JSON answer (internal).
%   BASE is the server address, ROUTE the path with its (encoded) query.
%   A struct or cell BODY is sent as JSON. An answer of status 400 or more
%   raises an error: with the server's problem document the identifier is
%   quartercar:<code>, otherwise quartercar:http_<status>.
%
%   Retries: an answer 429 (too many requests) or 503 (unavailable) is sent
%   again, up to RETRIES times, after the Retry-After the server asked for
%   (at most MAX_RETRY_WAIT seconds; a longer one is raised at once) or a
%   doubling pause. A submission (POST of a simulation, fit, sweep or
%   upload) carries an Idempotency-Key, KEY or a fresh one, kept across its
%   retries, and is also sent again when the connection fails or its answer
%   does not arrive: the server answers a repetition with the job the first
%   one queued or the run it stored, so a lost answer never does the work twice.
  if nargin < 7 || isempty(timeout_s)
    timeout_s = 60;
  end
  if nargin < 8
    key = '';
  end
  if isstruct(body) || iscell(body)
    body = jsonencode(body);
    content_type = 'application/json';
  end
  retries = 3;
  max_retry_wait = 10;
  submission = strcmpi(method, 'POST') && is_submission(route);
  if submission && isempty(key)
    key = qc_key();
  end
  url = [base route];
  attempt = 0;
  while true
    try
      [status, ctype, text, retry_after] = ...
          qc_http(method, url, body, content_type, token, timeout_s, key);
    catch err
      if ~submission || attempt >= retries || ~strcmp(err.identifier, 'quartercar:connection')
        rethrow(err);
      end
      pause(backoff(attempt));
      attempt = attempt + 1;
      continue;
    end
    if (status == 429 || status == 503) && attempt < retries
      delay = retry_after;
      if isnan(delay)
        delay = backoff(attempt);
      end
      if delay <= max_retry_wait
        pause(delay);
        attempt = attempt + 1;
        continue;
      end
    end
    break;
  end
  if status >= 400
    raise_problem(method, route, status, ctype, text);
  end
  data = [];
  if ~isempty(strfind(lower(ctype), 'json')) && ~isempty(strtrim(text))
    data = jsondecode(text);
  end
end

function yes = is_submission(route)
% Whether ROUTE (with or without its query) queues a job or stores an upload.
  path = strtok(route, '?');
  yes = any(strcmp(path, {'/api/v1/simulations', '/api/v1/fits', '/api/v1/sweeps', ...
                          '/api/v1/experiments'}));
end

function s = backoff(attempt)
% Seconds before retry ATTEMPT + 1 when the server named no time.
  s = min(0.5 * 2 ^ attempt, 8);
end

function raise_problem(method, route, status, ctype, text)
  problem = [];
  if ~isempty(strfind(lower(ctype), 'json'))
    try
      problem = jsondecode(text);
    catch
      problem = [];
    end
  end
  where = sprintf('%s %s', upper(method), route);
  if isstruct(problem) && isfield(problem, 'code') && ischar(problem.code)
    code = regexprep(problem.code, '[^A-Za-z0-9_]', '_');
    if isempty(code) || ~isletter(code(1))
      code = ['x' code];
    end
    msg = sprintf('quartercar: HTTP %d %s', status, problem.code);
    if isfield(problem, 'detail') && ischar(problem.detail)
      msg = sprintf('%s: %s', msg, problem.detail);
    end
    extra = {};
    for name = {'pointer', 'parameter', 'line', 'column', 'likely_unit'}
      key = name{1};
      if isfield(problem, key) && ~isempty(problem.(key))
        value = problem.(key);
        if isnumeric(value)
          value = sprintf('%g', value);
        end
        if ischar(value)
          extra{end+1} = sprintf('%s %s', key, value); %#ok<AGROW>
        end
      end
    end
    if ~isempty(extra)
      msg = sprintf('%s (%s)', msg, strjoin(extra, ', '));
    end
    msg = sprintf('%s [%s]', msg, where);
    error(['quartercar:' code], '%s', msg);
  end
  snippet = strtrim(text);
  if numel(snippet) > 200
    snippet = [snippet(1:200) '...'];
  end
  error(sprintf('quartercar:http_%d', status), 'quartercar: HTTP %d [%s]: %s', ...
        status, where, snippet);
end
