function [data, status, text] = qc_send(base, method, route, body, content_type, token, timeout_s)
% QC_SEND  Send a request to the server and decode its JSON answer (internal).
%   BASE is the server address, ROUTE the path with its (encoded) query.
%   A struct or cell BODY is sent as JSON. An answer of status 400 or more
%   raises an error: with the server's problem document the identifier is
%   quartercar:<code>, otherwise quartercar:http_<status>.
  if nargin < 7
    timeout_s = 60;
  end
  if isstruct(body) || iscell(body)
    body = jsonencode(body);
    content_type = 'application/json';
  end
  url = [base route];
  [status, ctype, text] = qc_http(method, url, body, content_type, token, timeout_s);
  if status >= 400
    raise_problem(method, route, status, ctype, text);
  end
  data = [];
  if ~isempty(strfind(lower(ctype), 'json')) && ~isempty(strtrim(text))
    data = jsondecode(text);
  end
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
