// The length of every function in the project's sources, by TypeScript's own parser: the house keeps
// each under FUNCTION_LINES_MAX (a test holds it to that), and `npm run house:lengths` prints the longest.
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { join, relative } from 'node:path';
import ts from 'typescript';
import { fromRoot } from './paths';

/** The most lines a function may span, its signature and closing brace included. */
export const FUNCTION_LINES_MAX = 150;

/** The folders whose functions are held to the limit. */
export const HOUSE_FOLDERS = ['site/src', 'worker/src', 'converter', 'scripts'];

export interface FunctionLength {
  /** File path from the repository root, with the line the function starts on. */
  where: string;
  /** Its name (a method's or a variable's), or `(anonymous)`. */
  name: string;
  lines: number;
}

function sourcesUnder(dir: string): string[] {
  return readdirSync(dir).flatMap((name) => {
    const path = join(dir, name);
    if (statSync(path).isDirectory()) return name === 'node_modules' || name === 'dist' ? [] : sourcesUnder(path);
    return /\.(ts|mts|mjs)$/.test(name) && !name.endsWith('.d.ts') ? [path] : [];
  });
}

function nameOf(node: ts.Node): string {
  const named = node as ts.Node & { name?: ts.Node };
  if (named.name && ts.isIdentifier(named.name)) return named.name.text;
  const parent = node.parent;
  if (parent && (ts.isVariableDeclaration(parent) || ts.isPropertyAssignment(parent)) && ts.isIdentifier(parent.name))
    return parent.name.text;
  return '(anonymous)';
}

/** Every function-like node of one source text, with its span in lines. */
export function functionLengthsOf(path: string, text: string): FunctionLength[] {
  const file = ts.createSourceFile(path, text, ts.ScriptTarget.Latest, true);
  const found: FunctionLength[] = [];
  const visit = (node: ts.Node): void => {
    if (ts.isFunctionLike(node) && 'body' in node && node.body) {
      const start = file.getLineAndCharacterOfPosition(node.getStart(file)).line;
      const end = file.getLineAndCharacterOfPosition(node.getEnd()).line;
      found.push({ where: `${path}:${start + 1}`, name: nameOf(node), lines: end - start + 1 });
    }
    ts.forEachChild(node, visit);
  };
  visit(file);
  return found;
}

/** The functions of the house's folders, longest first (the pages' .astro files hold markup, their scripts are modules under site/src/scripts). */
export function houseFunctionLengths(root = fromRoot()): FunctionLength[] {
  return HOUSE_FOLDERS.flatMap((folder) =>
    sourcesUnder(join(root, folder)).flatMap((path) => functionLengthsOf(relative(root, path), readFileSync(path, 'utf8'))),
  ).sort((a, b) => b.lines - a.lines);
}
