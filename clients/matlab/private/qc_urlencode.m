function out = qc_urlencode(value)
% QC_URLENCODE  Percent-encode text for a URL query or path (internal).
%   Letters, digits and - _ . ~ stay; every other byte of the UTF-8 form
%   becomes %XX. Numbers and logicals are written as JSON would.
  if islogical(value) || isnumeric(value)
    value = qc_num2str(value);
  end
  bytes = double(unicode2native(char(value), 'UTF-8'));
  keep = (bytes >= 48 & bytes <= 57) | (bytes >= 65 & bytes <= 90) | ...
         (bytes >= 97 & bytes <= 122) | bytes == 45 | bytes == 95 | ...
         bytes == 46 | bytes == 126;
  parts = cell(1, numel(bytes));
  for k = 1:numel(bytes)
    if keep(k)
      parts{k} = char(bytes(k));
    else
      parts{k} = sprintf('%%%02X', bytes(k));
    end
  end
  out = [parts{:}];
end
