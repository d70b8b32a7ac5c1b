function [status, ctype, text, retry_after] = qc_http(method, url, body, content_type, token, timeout_s, key)
% QC_HTTP  One HTTP exchange that keeps the status and body of errors (internal).
%   [STATUS, CTYPE, TEXT, RETRY_AFTER] = QC_HTTP(METHOD, URL, BODY,
%   CONTENT_TYPE, TOKEN, TIMEOUT_S, KEY) sends BODY (char, sent as UTF-8, or
%   uint8 bytes; empty for none), with KEY as its Idempotency-Key header
%   unless KEY is empty, and returns the status code, the response's content
%   type, its body as text and its Retry-After in seconds (NaN when absent or
%   not a number), for every status: a 4xx or 5xx answer is returned, not
%   raised. Only a failure to reach the server, or an answer that does not
%   arrive, raises quartercar:connection.
%
%   Why not webread/webwrite: GNU Octave 7's webwrite cannot send a raw JSON
%   or text body (it splits the text at '=' and '&' into form fields) and
%   both functions report any error status as the bare message "HTTP
%   response code said error", without the status or the body. So the
%   exchange is made with Java's HttpURLConnection, present in MATLAB and
%   in Octave with a JVM (Debian's octave package pulls in a Java runtime),
%   or, where there is no JVM, with the curl program via system().
%   Env QUARTERCAR_HTTP = java | curl forces one of the two.
  if nargin < 6 || isempty(timeout_s)
    timeout_s = 60;
  end
  if nargin < 7
    key = '';
  end
  if ischar(body)
    body = unicode2native(body, 'UTF-8');
  end
  body = uint8(body(:)');
  backend = lower(getenv('QUARTERCAR_HTTP'));
  if isempty(backend)
    if usejava('jvm')
      backend = 'java';
    else
      backend = 'curl';
    end
  end
  switch backend
    case 'java'
      [status, ctype, text, retry_after] = via_java(method, url, body, content_type, token, timeout_s, key);
    case 'curl'
      [status, ctype, text, retry_after] = via_curl(method, url, body, content_type, token, timeout_s, key);
    otherwise
      error('quartercar:usage', ...
            'quartercar: QUARTERCAR_HTTP must be java or curl, not "%s"', backend);
  end
end

function [status, ctype, text, retry_after] = via_java(method, url, body, content_type, token, timeout_s, key)
  try
    conn = javaObject('java.net.URL', url).openConnection();
    conn.setRequestMethod(upper(method));
    conn.setConnectTimeout(int32(min(timeout_s, 10) * 1000));
    conn.setReadTimeout(int32(timeout_s * 1000));
    conn.setUseCaches(false);
    conn.setRequestProperty('Accept', 'application/json, application/problem+json, */*');
    if ~isempty(token)
      conn.setRequestProperty('Authorization', ['Bearer ' token]);
    end
    if ~isempty(key)
      conn.setRequestProperty('Idempotency-Key', key);
    end
    if ~isempty(body)
      conn.setDoOutput(true);
      conn.setRequestProperty('Content-Type', content_type);
      out = conn.getOutputStream();
      out.write(typecast(body, 'int8'));
      out.close();
    end
    status = double(conn.getResponseCode());
    if status >= 400
      stream = conn.getErrorStream();
    else
      stream = conn.getInputStream();
    end
    ctype = conn.getContentType();
    if isempty(ctype)
      ctype = '';
    else
      ctype = char(ctype);
    end
    retry_after = retry_seconds(conn.getHeaderField('Retry-After'));
    text = '';
    if ~isempty(stream)
      scanner = javaObject('java.util.Scanner', stream, 'UTF-8');
      scanner.useDelimiter('\A');
      if scanner.hasNext()
        text = char(scanner.next());
      end
      scanner.close();
    end
  catch err
    error('quartercar:connection', 'quartercar: %s %s failed: %s', ...
          upper(method), url, err.message);
  end
end

function [status, ctype, text, retry_after] = via_curl(method, url, body, content_type, token, timeout_s, key)
  [rc, ~] = system('curl --version');
  if rc ~= 0
    error('quartercar:connection', ...
          'quartercar: no Java and no curl program: cannot reach %s', url);
  end
  stem = tempname();
  headers = [stem '.headers'];
  payload = [stem '.body'];
  answer = [stem '.answer'];
  received = [stem '.received'];
  cleanup = onCleanup(@() remove_files({headers, payload, answer, received}));
  % The token goes into a header file, not onto the command line, so that
  % it does not show in the process list.
  fid = fopen(headers, 'w');
  fprintf(fid, 'Accept: application/json, application/problem+json, */*\n');
  if ~isempty(token)
    fprintf(fid, 'Authorization: Bearer %s\n', token);
  end
  if ~isempty(key)
    fprintf(fid, 'Idempotency-Key: %s\n', key);
  end
  if ~isempty(body)
    fprintf(fid, 'Content-Type: %s\n', content_type);
  end
  fclose(fid);
  cmd = sprintf('curl -sS -X %s -H @%s -o %s -D %s -w %s --max-time %d', ...
                upper(method), quote(headers), quote(answer), quote(received), ...
                quote('%{http_code} %{content_type}'), ceil(timeout_s));
  if ~isempty(body)
    fid = fopen(payload, 'w');
    fwrite(fid, body, 'uint8');
    fclose(fid);
    cmd = [cmd ' --data-binary @' quote(payload)];
  end
  cmd = [cmd ' ' quote(url) ' 2>&1'];
  [rc, out] = system(cmd);
  if rc ~= 0
    error('quartercar:connection', 'quartercar: %s %s failed: curl exit %d: %s', ...
          upper(method), url, rc, strtrim(out));
  end
  out = strtrim(out);
  space = find(out == ' ', 1);
  if isempty(space)
    status = str2double(out);
    ctype = '';
  else
    status = str2double(out(1:space-1));
    ctype = strtrim(out(space+1:end));
  end
  text = '';
  fid = fopen(answer, 'r');
  if fid >= 0
    bytes = fread(fid, Inf, 'uint8=>uint8')';
    fclose(fid);
    text = native2unicode(bytes, 'UTF-8');
  end
  retry_after = NaN;
  fid = fopen(received, 'r');
  if fid >= 0
    head = fread(fid, Inf, 'uint8=>char')';
    fclose(fid);
    found = regexpi(head, 'retry-after:\s*([^\r\n]*)', 'tokens', 'once');
    if ~isempty(found)
      retry_after = retry_seconds(found{1});
    end
  end
end

function s = retry_seconds(value)
% A Retry-After value in seconds: NaN unless it is a number of seconds (an
% HTTP date, which this server never sends, counts as none).
  s = NaN;
  if ~isempty(value)
    s = str2double(strtrim(char(value)));
  end
end

function q = quote(s)
  if ispc
    q = ['"' strrep(s, '"', '\"') '"'];
  else
    q = ['''' strrep(s, '''', '''\''''') ''''];
  end
end

function remove_files(files)
  for k = 1:numel(files)
    if exist(files{k}, 'file')
      delete(files{k});
    end
  end
end
