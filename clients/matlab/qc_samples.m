function samples = qc_samples(url, run_id, channels, token)
% QC_SAMPLES  Read a run's samples as column vectors by channel name.
%   S = QC_SAMPLES(URL, RUN_ID) returns every channel of run RUN_ID.
%   S = QC_SAMPLES(URL, RUN_ID, CHANNELS) returns only CHANNELS, a cell of
%   names ({'t', 'z_s'}) or one comma-separated text ('t,z_s'); {} or ''
%   means all.
%   S = QC_SAMPLES(URL, RUN_ID, CHANNELS, TOKEN) uses the API token TOKEN.
%
%   S is a struct with one field per channel, each a column vector of
%   doubles of the same length; a gap in a track (JSON null, e.g. frames
%   where Tracker lost the unsprung mass) is NaN.
%
%   URL: the server address; '' or [] means env QUARTERCAR_URL, and when
%   that is unset too, http://127.0.0.1:8080.
%   TOKEN: an API token (qc_...); when absent or '', env QUARTERCAR_TOKEN;
%   when that is unset too, no Authorization header is sent.
%   Errors carry the identifier quartercar:<code> of the server's problem
%   document (see QC_API), e.g. quartercar:not_found for an unknown run.
%
%   Example:
%     s = qc_samples('', run.id, {'t', 'z_s'});
%     plot(s.t, s.z_s)
%
%   See also QC_SIMULATE, QC_UPLOAD, QC_API.
  if nargin < 2
    error('quartercar:usage', 'usage: qc_samples(url, run_id[, channels[, token]])');
  end
  if nargin < 3
    channels = {};
  end
  if nargin < 4
    token = '';
  end
  [base, token] = qc_config(url, token);
  route = ['/api/v1/runs/' qc_urlencode(run_id) '/samples'];
  if ischar(channels) && ~isempty(channels)
    channels = strsplit(channels, ',');
  end
  if ~isempty(channels)
    names = cellfun(@(c) qc_urlencode(strtrim(c)), channels, 'UniformOutput', false);
    route = [route '?channels=' strjoin(names, ',')];
  end
  data = qc_send(base, 'GET', route, [], '', token);
  samples = struct();
  if isempty(data)
    return;
  end
  names = fieldnames(data);
  for k = 1:numel(names)
    samples.(names{k}) = as_column(data.(names{k}));
  end
end

function v = as_column(x)
  % jsondecode makes null inside a number array NaN already; a cell comes
  % back when an array holds only nulls or mixes in other values.
  if iscell(x)
    v = NaN(numel(x), 1);
    for k = 1:numel(x)
      if isnumeric(x{k}) && isscalar(x{k})
        v(k) = double(x{k});
      end
    end
  elseif isnumeric(x) || islogical(x)
    v = double(x(:));
  else
    v = x;
  end
end
