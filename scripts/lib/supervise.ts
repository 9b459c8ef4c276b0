// A long-lived child (wrangler dev and its workerd) that ends with whoever started it, however that
// ends: a signal, a closed terminal (SIGHUP), or SIGKILL, which no handler sees. The child runs in a
// process group of its own (so one signal ends workerd too), and beside it a small watchdog process
// polls the processes that own it (this task, the tsx that runs it, and the bootstrap that started
// that, from TESSERA_BOOTSTRAP_PID); when one is gone it ends the group (TERM, then KILL) and the
// task if it is still there (orphaned), then itself. It signals nothing else: never an owner.
// Plain JavaScript, run by this Node itself with -e: nothing to build.
import { type ChildProcess, spawn, type SpawnOptions } from 'node:child_process';

/** How often the watchdog looks, and how long a TERMed group has before KILL. */
const WATCH_MS = 300;
const GRACE_MS = 5000;

const WATCHDOG = `
const [group, task, ...others] = process.argv.slice(1).map(Number);
const owners = [task, ...others];
const alive = (pid) => { try { process.kill(pid, 0); return true; } catch (e) { return e.code === 'EPERM'; } };
const signal = (pid, name) => { try { process.kill(pid, name); } catch {} };
const timer = setInterval(() => {
  if (!alive(-group)) process.exit(0);
  if (owners.every(alive)) return;
  clearInterval(timer);
  signal(-group, 'SIGTERM');
  signal(task, 'SIGTERM');
  setTimeout(() => { signal(-group, 'SIGKILL'); process.exit(0); }, ${GRACE_MS});
}, ${WATCH_MS});
`;

/** The processes whose end ends a supervised child: this one (first: the task), its parent, and the bootstrap if any. */
export function owners(): number[] {
  const bootstrap = Number(process.env['TESSERA_BOOTSTRAP_PID'] ?? NaN);
  return [...new Set([process.pid, process.ppid, ...(Number.isInteger(bootstrap) && bootstrap > 1 ? [bootstrap] : [])])];
}

/** Spawns `command` in a group of its own, watched over as above. stopGroup() ends it. */
export function spawnSupervised(command: string, args: readonly string[], options: SpawnOptions = {}): ChildProcess {
  const child = spawn(command, args, { ...options, detached: true });
  if (child.pid !== undefined) {
    const watchdog = spawn(process.execPath, ['-e', WATCHDOG, String(child.pid), ...owners().map(String)], {
      detached: true,
      stdio: 'ignore',
    });
    watchdog.unref();
  }
  return child;
}

/** Ends a supervised child's whole group (SIGTERM); nothing when it has ended already. */
export function stopGroup(child: ChildProcess, signal: NodeJS.Signals = 'SIGTERM'): void {
  if (child.pid === undefined || child.exitCode !== null || child.signalCode !== null) return;
  signalGroup(child.pid, signal);
}

/** Sends `signal` to the process group `pid` leads (what it started too, even once it has ended itself). */
export function signalGroup(pid: number, signal: NodeJS.Signals): void {
  try {
    process.kill(-pid, signal);
  } catch {
    // The group is already gone.
  }
}
