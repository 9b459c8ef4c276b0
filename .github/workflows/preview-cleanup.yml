name: preview-cleanup

# When a pull request closes (merged or not), its preview database tessera-pr-<number> is deleted.
# pull_request_target runs this file as it is on the base branch, and the job checks out no code of
# the pull request: it only calls wrangler, pinned, with the preview token. The `preview-cleanup`
# environment holds CLOUDFLARE_PREVIEW_API_TOKEN and CLOUDFLARE_ACCOUNT_ID without required
# reviewers, so the clean-up needs no approval; it is therefore limited to the main branch
# (.github/environments.json, checked by `npm run ci:environments`), so that a workflow a pusher
# adds on a branch cannot name it and get the token.
on:
  pull_request_target:
    types: [closed]

permissions: {}

jobs:
  cleanup:
    if: github.event.pull_request.head.repo.full_name == github.repository
    runs-on: ubuntu-latest
    timeout-minutes: 5
    environment: preview-cleanup
    env:
      HAS_TOKEN: ${{ secrets.CLOUDFLARE_PREVIEW_API_TOKEN != '' && secrets.CLOUDFLARE_ACCOUNT_ID != '' }}
      WRANGLER_SEND_METRICS: "false"
    steps:
      - name: No clean-up without its secrets
        if: env.HAS_TOKEN != 'true'
        run: echo "::notice title=No preview clean-up::Set CLOUDFLARE_PREVIEW_API_TOKEN and CLOUDFLARE_ACCOUNT_ID in the preview-cleanup environment."
      - if: env.HAS_TOKEN == 'true'
        uses: actions/setup-node@49933ea5288caeca8642d1e84afbd3f7d6820020 # v4.4.0
        with:
          node-version: 20
      - name: Delete the pull request's database
        if: env.HAS_TOKEN == 'true'
        run: |
          name="tessera-pr-${PR_NUMBER}"
          found=$(npx --yes wrangler@4.86.0 d1 list --json | node -e 'const n = process.argv[1]; let t = ""; process.stdin.on("data", (d) => (t += d)).on("end", () => process.stdout.write(JSON.parse(t).some((d) => d.name === n) ? "yes" : ""));' "$name")
          if [ -n "$found" ]; then
            npx --yes wrangler@4.86.0 d1 delete "$name" --skip-confirmation
          else
            echo "no database ${name}"
          fi
        env:
          CLOUDFLARE_API_TOKEN: ${{ secrets.CLOUDFLARE_PREVIEW_API_TOKEN }}
          CLOUDFLARE_ACCOUNT_ID: ${{ secrets.CLOUDFLARE_ACCOUNT_ID }}
          PR_NUMBER: ${{ github.event.pull_request.number }}
