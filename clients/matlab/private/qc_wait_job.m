function view = qc_wait_job(base, route, view, token, limit_s)
% QC_WAIT_JOB  Poll ROUTE until the job in VIEW has finished (internal).
%   VIEW is a run or fit as the server returned it, with a `status` field.
%   Polls for at most LIMIT_S seconds; raises quartercar:timeout after that.
  started = tic;
  pause_s = 0.2;
  while any(strcmp(view.status, {'queued', 'running'}))
    if toc(started) > limit_s
      error('quartercar:timeout', ...
            'quartercar: %s still %s after %g s', route, view.status, limit_s);
    end
    pause(pause_s);
    pause_s = min(2 * pause_s, 2);
    view = qc_send(base, 'GET', route, [], '', token);
  end
end
