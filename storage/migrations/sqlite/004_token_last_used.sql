-- Schema version 4: when each API token was last used (RFC 3339 UTC, NULL if never), so an
-- engineer can see which tokens are alive before revoking the rest. The server records it at
-- most once a minute per token: authentication must not turn every request into a write.
ALTER TABLE api_tokens ADD COLUMN last_used_at TEXT;
