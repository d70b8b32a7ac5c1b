function key = qc_key()
% QC_KEY  A fresh Idempotency-Key: 128 random bits as 32 hex digits (internal).
%   The bits come from the operating system (/dev/urandom) or from Java's
%   UUID generator, never from rand: a lab script may seed rand to repeat its
%   own work, and two runs of such a script must not send the same key.
  bytes = [];
  fid = fopen('/dev/urandom', 'r');
  if fid >= 0
    bytes = fread(fid, 16, 'uint8=>uint8')';
    fclose(fid);
  end
  if numel(bytes) == 16
    key = sprintf('%02x', bytes);
  elseif usejava('jvm')
    uuid = char(javaMethod('randomUUID', 'java.util.UUID').toString());
    key = strrep(uuid, '-', '');
  else
    error('quartercar:usage', ...
          'quartercar: no source of random bits for an Idempotency-Key');
  end
end
