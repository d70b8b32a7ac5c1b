function run = qc_upload(url, path, metadata, token)
% QC_UPLOAD  Upload a Tracker export; the server stores and analyses it.
%   RUN = QC_UPLOAD(URL, PATH) sends the file PATH (Tracker's data export or
%   a table copy, tab, comma or semicolon separated) to the server at URL.
%   RUN = QC_UPLOAD(URL, PATH, METADATA) adds the upload's metadata.
%   RUN = QC_UPLOAD(URL, PATH, METADATA, TOKEN) uses the API token TOKEN.
%
%   The file goes as a raw text/plain body and the metadata as query
%   parameters (MATLAB's webwrite cannot send multipart forms). METADATA is
%   a struct with any of these fields:
%     name      run name (default: the file name without its extension)
%     test      'free' (released, left to decay) or 'forced' (cam-driven)
%     units     length unit of columns without one: 'm', 'cm' or 'mm'
%     fps       frame rate [1/s], overriding the file's time column
%     load_kg, rpm, lobes, notes, copy, force
%     sprung, unsprung   names of the Tracker tracks of the two masses
%                        (or a field tracks with sprung/unsprung)
%     params    struct of the bench's measured parameters (m_s, k_s, ...)
%     tags      struct of labels, e.g. struct('group', '3'), sent as
%               repeated tag=KEY:VALUE
%   The file name is sent as `filename` unless METADATA has one.
%
%   RUN is the stored experiment: id, channels, analysis (RUN.analysis.z_s
%   .free.natural_frequency_hz for a free test), diagnostics of how the file
%   was read, and duplicate (true when the same bytes were stored before:
%   then RUN is that earlier run; set copy = true for a new one).
%
%   URL: the server address; '' or [] means env QUARTERCAR_URL, and when
%   that is unset too, http://127.0.0.1:8080.
%   TOKEN: an API token (qc_...); when absent or '', env QUARTERCAR_TOKEN;
%   when that is unset too, no Authorization header is sent.
%   Errors carry the identifier quartercar:<code> of the server's problem
%   document (see QC_API), e.g. quartercar:implausible_units.
%
%   Example:
%     run = qc_upload('', 'release1.txt', struct('test', 'free', ...
%                     'tags', struct('group', '3')));
%     run.analysis.z_s.free.natural_frequency_hz
%
%   See also QC_SAMPLES, QC_COMPARE, QC_FIT.
  if nargin < 2
    error('quartercar:usage', 'usage: qc_upload(url, path[, metadata[, token]])');
  end
  if nargin < 3 || isempty(metadata)
    metadata = struct();
  end
  if nargin < 4
    token = '';
  end
  [base, token] = qc_config(url, token);
  fid = fopen(path, 'r');
  if fid < 0
    error('quartercar:file', 'qc_upload: cannot open %s', path);
  end
  bytes = fread(fid, Inf, 'uint8=>uint8')';
  fclose(fid);
  if ~isfield(metadata, 'filename')
    [~, stem, ext] = fileparts(path);
    metadata.filename = [stem ext];
  end
  query = {};
  keys = fieldnames(metadata);
  for k = 1:numel(keys)
    key = keys{k};
    value = metadata.(key);
    switch key
      case 'tags'
        labels = fieldnames(value);
        for j = 1:numel(labels)
          query{end+1} = ['tag=' qc_urlencode([labels{j} ':' text_of(value.(labels{j}))])]; %#ok<AGROW>
        end
      case {'params', 'tracks'}
        inner = fieldnames(value);
        for j = 1:numel(inner)
          query{end+1} = [qc_urlencode(inner{j}) '=' qc_urlencode(value.(inner{j}))]; %#ok<AGROW>
        end
      otherwise
        if ~isempty(value)
          query{end+1} = [qc_urlencode(key) '=' qc_urlencode(value)]; %#ok<AGROW>
        end
    end
  end
  route = '/api/v1/experiments';
  if ~isempty(query)
    route = [route '?' strjoin(query, '&')];
  end
  run = qc_send(base, 'POST', route, bytes, 'text/plain; charset=utf-8', token);
end

function s = text_of(value)
  if ischar(value)
    s = value;
  else
    s = qc_num2str(value);
  end
end
