import { describe, expect, it } from 'vitest';
import { ApiFailure } from '../../../site/src/ui/api';
import { reasonOf, Refusal, samePassword } from '../../../site/src/ui/forms';

describe('what a form says when its action fails', () => {
  it('gives the page’s own refusal, else the server’s reason at the first field named, else its message', () => {
    expect(reasonOf(new Refusal('The two passwords differ.'), ['password'])).toBe('The two passwords differ.');
    const failure = new ApiFailure(400, 'invalid_request', 'Some fields are missing or invalid.', {
      next: 'This password is too common.',
      current: 'Wrong.',
    });
    expect(reasonOf(failure, ['current', 'next'])).toBe('Wrong.');
    expect(reasonOf(failure, ['other'])).toBe('This password is too common.');
    expect(reasonOf(new ApiFailure(409, 'already_used', 'This invitation was used already.'), ['code'])).toBe(
      'This invitation was used already.',
    );
    expect(reasonOf(new TypeError('Failed to fetch'), [])).toBe('The server could not be reached; try again.');
  });

  it('takes a password typed twice, or refuses', () => {
    const data = new FormData();
    data.set('next', 'violet lantern 42');
    data.set('again', 'violet lantern 42');
    expect(samePassword(data, 'next', 'again')).toBe('violet lantern 42');
    data.set('again', 'violet lantern 43');
    expect(() => samePassword(data, 'next', 'again')).toThrow(Refusal);
  });
});
