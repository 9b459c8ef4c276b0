// `npm run house:lengths -- [--top N]`: the longest functions of the house's folders, with their
// lengths in lines, against the limit a unit test holds them to.
import { defineCli, integerOption, parseCommandLine, runCli } from './lib/cli';
import { FUNCTION_LINES_MAX, houseFunctionLengths } from './lib/function-lengths';

const spec = defineCli({
  name: 'house:lengths',
  usage:
    'usage: npm run house:lengths -- [--top N]\n  the N (default 10) longest functions in site/src, worker/src, converter/ and scripts/',
  options: { top: { type: 'string' } },
});

runCli(spec, async (argv) => {
  const { values } = parseCommandLine(spec, argv);
  const top = integerOption('top', values.top, 1) ?? 10;
  const all = houseFunctionLengths();
  for (const f of all.slice(0, top)) console.log(`${String(f.lines).padStart(5)}  ${f.name}  ${f.where}`);
  const over = all.filter((f) => f.lines > FUNCTION_LINES_MAX).length;
  console.log(`${over} function(s) over ${FUNCTION_LINES_MAX} lines`);
});
