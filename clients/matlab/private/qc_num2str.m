function s = qc_num2str(x)
% QC_NUM2STR  The shortest decimal text that reads back as the same double (internal).
  if islogical(x)
    if x, s = 'true'; else, s = 'false'; end
    return;
  end
  x = double(x);
  for digits = 15:17
    s = sprintf('%.*g', digits, x);
    if str2double(s) == x
      return;
    end
  end
end
