function [base, token] = qc_config(url, token)
% QC_CONFIG  Resolve the server address and the API token (internal).
%   The address is URL when not empty, else env QUARTERCAR_URL, else
%   http://127.0.0.1:8080. The token is TOKEN when not empty, else env
%   QUARTERCAR_TOKEN, else '' (no Authorization header is sent).
  if nargin < 1 || isempty(url)
    url = getenv('QUARTERCAR_URL');
  end
  if isempty(url)
    url = 'http://127.0.0.1:8080';
  end
  if ~ischar(url)
    error('quartercar:usage', 'quartercar: the server address must be text');
  end
  base = url;
  while ~isempty(base) && base(end) == '/'
    base = base(1:end-1);
  end
  if nargin < 2 || isempty(token)
    token = getenv('QUARTERCAR_TOKEN');
  end
  if isempty(token)
    token = '';
  end
  if ~ischar(token)
    error('quartercar:usage', 'quartercar: the token must be text');
  end
end
