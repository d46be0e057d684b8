// The ASCII .fap format (MPEG4_FBA.md section 4.1) as visage, Xface and VREng read it.
//
// Reading: lines are split into whitespace-separated tokens (CR/LF, spaces and tabs all fine); a line whose
// first non-blank character is '#' is a comment, blank lines are skipped. A record never spans a line
// break: the 68 mask entries are on one line, optionally followed on that same line by the frame's values
// (the one-line layout some tools write), else the values are the whole next line. That rule is what tells
// a short mask from a missing value, which a bare token stream cannot.
//
// Masked-out FAPs: by default (FapReadOptions::hold_masked_values) a FAP whose mask bit is 0 keeps the
// value it had in the previous frame, 0 before it was first sent. Reason: FAP values are absolute (section
// 0) and a 0 mask bit means "not sent in this frame"; visage and VREng hold the last value, and a stream
// that sends a FAP only when it changes (as the bitstream's masks invite) would otherwise snap back to
// neutral between changes. Xface's per-frame reset to 0 is available with hold_masked_values = false;
// files that send every FAP in every frame (as Xface's own) read the same either way.
#include "mpeg4/fap_file.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <iterator>
#include <optional>
#include <ostream>
#include <span>

namespace facedrive::mpeg4
{
namespace
{
constexpr std::size_t viseme_fields = 4;
constexpr std::size_t expression_fields = 6;

struct Line
{
    std::size_t number = 0; // 1-based line in the file
    std::vector<std::string_view> tokens;
};

bool is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

std::vector<std::string_view> split_tokens(std::string_view text)
{
    std::vector<std::string_view> tokens;
    std::size_t i = 0;
    while (i < text.size())
    {
        while (i < text.size() && is_blank(text[i]))
        {
            ++i;
        }
        const std::size_t start = i;
        while (i < text.size() && !is_blank(text[i]))
        {
            ++i;
        }
        if (i > start)
        {
            tokens.push_back(text.substr(start, i - start));
        }
    }
    return tokens;
}

std::string in_quotes(std::string_view token)
{
    return "'" + std::string(token) + "'";
}

std::string fap_label(std::size_t index)
{
    const FapInfo& info = fap_table()[index];
    return "FAP " + std::to_string(info.id.number) + " (" + std::string(info.name) + ")";
}

// A whole token as a number of type T (a leading '+' allowed); nullopt when anything is left over.
template <typename T>
std::optional<T> parse_number(std::string_view token)
{
    if (token.starts_with('+'))
    {
        token.remove_prefix(1);
    }
    T value{};
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (token.empty() || ec != std::errc() || end != token.data() + token.size())
    {
        return std::nullopt;
    }
    return value;
}

std::optional<double> parse_double(std::string_view token)
{
    return parse_number<double>(token);
}

std::optional<int> parse_int(std::string_view token)
{
    return parse_number<int>(token);
}

class Parser
{
public:
    Parser(std::string text, std::string source, const FapReadOptions& options)
        : text_(std::move(text)), source_(std::move(source)), options_(options)
    {
    }

    FapReadResult parse()
    {
        split_lines();
        FapReadResult result;
        const Line& header = next_line("the header 'VERSION NAME FPS NFRAMES'");
        const int declared_frames = parse_header(header, result.sequence);
        result.sequence.comments = std::move(header_comments_);

        while (pos_ < lines_.size())
        {
            read_frame(result);
        }
        const auto frames = result.sequence.frames.size();
        if (frames != static_cast<std::size_t>(declared_frames))
        {
            const std::string message = "the header declares " + std::to_string(declared_frames) +
                                        " frames (NFRAMES), but the file has " + std::to_string(frames);
            if (options_.strict)
            {
                fail(header.number, "expected " + std::to_string(declared_frames) +
                                        " frames as NFRAMES says, got " + std::to_string(frames));
            }
            result.warnings.push_back(at_file_line(source_, header.number, message));
        }
        fill_masked_values(result.sequence, options_.hold_masked_values);
        return result;
    }

private:
    [[noreturn]] void fail(std::size_t line, const std::string& message) const
    {
        throw Error(at_file_line(source_, line, message));
    }

    void split_lines()
    {
        std::size_t start = 0;
        std::size_t number = 0;
        bool header_seen = false;
        while (start <= text_.size())
        {
            std::size_t end = text_.find('\n', start);
            if (end == std::string::npos)
            {
                end = text_.size();
            }
            ++number;
            std::string_view line(text_.data() + start, end - start);
            if (line.ends_with('\r'))
            {
                line.remove_suffix(1);
            }
            const auto first = line.find_first_not_of(" \t");
            if (first != std::string_view::npos && line[first] == '#')
            {
                if (!header_seen)
                {
                    std::string_view comment = line.substr(first + 1);
                    if (comment.starts_with(' '))
                    {
                        comment.remove_prefix(1);
                    }
                    header_comments_.emplace_back(comment);
                }
            }
            else if (auto tokens = split_tokens(line); !tokens.empty())
            {
                header_seen = true;
                lines_.push_back(Line{number, std::move(tokens)});
            }
            last_line_ = number;
            start = end + 1;
        }
        if (!text_.empty() && text_.back() == '\n')
        {
            --last_line_; // the empty piece after the final newline is not a line
        }
        last_line_ = std::max<std::size_t>(last_line_, 1);
    }

    const Line& next_line(const std::string& expected)
    {
        if (pos_ >= lines_.size())
        {
            fail(last_line_, "expected " + expected + ", got end of file");
        }
        return lines_[pos_++];
    }

    int parse_header(const Line& line, FapSequence& sequence)
    {
        const auto& t = line.tokens;
        if (t.size() != 4)
        {
            fail(line.number, "expected the header 'VERSION NAME FPS NFRAMES' (4 fields), got " +
                                  std::to_string(t.size()) + " field(s) starting with " + in_quotes(t[0]));
        }
        if (!parse_double(t[0]))
        {
            fail(line.number,
                 "expected a numeric VERSION (e.g. 2.1) as the header's first field, got " + in_quotes(t[0]));
        }
        const auto fps = parse_double(t[2]);
        if (!fps || !std::isfinite(*fps) || *fps <= 0)
        {
            fail(line.number,
                 "expected a positive frame rate FPS as the header's third field, got " + in_quotes(t[2]));
        }
        const auto frames = parse_int(t[3]);
        if (!frames || *frames < 0)
        {
            fail(line.number, "expected a non-negative integer NFRAMES as the header's fourth field, got " +
                                  in_quotes(t[3]));
        }
        sequence.version = std::string(t[0]);
        sequence.name = std::string(t[1]);
        sequence.frame_rate = *fps;
        return *frames;
    }

    void read_frame(FapReadResult& result)
    {
        const std::size_t frame_index = result.sequence.frames.size();
        const Line& mask_line = lines_[pos_++];
        const auto& t = mask_line.tokens;
        if (t.size() < fap_count)
        {
            fail(mask_line.number, "expected a mask line of 68 entries (0/1 for FAP 1..68) for frame #" +
                                       std::to_string(frame_index) + ", got " + std::to_string(t.size()) +
                                       " entries");
        }
        FapFrame frame;
        std::size_t needed = 1; // frame number
        for (std::size_t i = 0; i < static_cast<std::size_t>(fap_count); ++i)
        {
            if (t[i] != "0" && t[i] != "1")
            {
                fail(mask_line.number,
                     "expected mask entry 0 or 1 for " + fap_label(i) + ", got " + in_quotes(t[i]));
            }
            if (t[i] == "1")
            {
                frame.mask.set(i);
                needed += i == 0 ? viseme_fields : i == 1 ? expression_fields : 1;
            }
        }

        // The values: the rest of the mask line (one-line layout) or the whole next line.
        std::span<const std::string_view> values;
        std::size_t values_line = mask_line.number;
        if (t.size() > static_cast<std::size_t>(fap_count))
        {
            values = std::span<const std::string_view>(t).subspan(fap_count);
            if (values.size() != needed)
            {
                fail(mask_line.number,
                     "expected 68 mask entries, optionally followed on the same line by the " +
                         std::to_string(needed) + " values the mask asks for, got " +
                         std::to_string(t.size()) + " entries");
            }
        }
        else
        {
            const Line& line = next_line("the value line of frame #" + std::to_string(frame_index) +
                                         " (mask on line " + std::to_string(mask_line.number) + ")");
            values = line.tokens;
            values_line = line.number;
            if (values.size() != needed)
            {
                fail(values_line, "expected " + std::to_string(needed) +
                                      " values (frame number, then the FAPs the mask on line " +
                                      std::to_string(mask_line.number) + " sets), got " +
                                      std::to_string(values.size()) +
                                      (values.size() < needed ? " (missing values)" : " (too many values)"));
            }
        }
        parse_values(values, values_line, frame, result);
        result.sequence.frames.push_back(frame);
    }

    void parse_values(std::span<const std::string_view> values, std::size_t line, FapFrame& frame,
                      FapReadResult& result) const
    {
        const auto frame_number = parse_int(values[0]);
        if (!frame_number)
        {
            fail(line, "expected an integer frame number, got " + in_quotes(values[0]));
        }
        frame.frame_number = *frame_number;
        const auto& frames = result.sequence.frames;
        if (options_.strict &&
            (*frame_number < 0 || (!frames.empty() && *frame_number <= frames.back().frame_number)))
        {
            fail(line, "expected a frame number greater than " +
                           std::to_string(frames.empty() ? -1 : frames.back().frame_number) + ", got " +
                           in_quotes(values[0]));
        }

        std::size_t k = 1;
        auto next_int = [&](std::string_view field)
        {
            const auto value = parse_int(values[k]);
            if (!value)
            {
                fail(line, "expected an integer " + std::string(field) + ", got " + in_quotes(values[k]));
            }
            ++k;
            return *value;
        };
        if (frame.mask.test(0))
        {
            frame.viseme = {next_int("viseme_select1 (FAP 1)"), next_int("viseme_select2 (FAP 1)"),
                            next_int("viseme_blend (FAP 1)"), next_int("viseme_def (FAP 1)")};
        }
        if (frame.mask.test(1))
        {
            auto& e = frame.expression;
            e.select1 = next_int("expression_select1 (FAP 2)");
            e.intensity1 = next_int("expression_intensity1 (FAP 2)");
            e.select2 = next_int("expression_select2 (FAP 2)");
            e.intensity2 = next_int("expression_intensity2 (FAP 2)");
            e.init_face = next_int("init_face (FAP 2)");
            e.def = next_int("expression_def (FAP 2)");
        }
        if (options_.strict)
        {
            check_high_level_ranges(frame, line);
        }
        for (std::size_t i = 2; i < static_cast<std::size_t>(fap_count); ++i)
        {
            if (!frame.mask.test(i))
            {
                continue;
            }
            const auto value = parse_double(values[k]);
            if (!value)
            {
                fail(line, "expected a number for " + fap_label(i) + ", got " + in_quotes(values[k]));
            }
            if (!std::isfinite(*value))
            {
                if (options_.strict)
                {
                    fail(line,
                         "expected a finite number for " + fap_label(i) + ", got " + in_quotes(values[k]));
                }
                result.warnings.push_back(at_file_line(source_, line,
                                                       fap_label(i) + " of frame " +
                                                           std::to_string(*frame_number) + " is " +
                                                           in_quotes(values[k]) + "; read as 0"));
            }
            frame.values[i] = std::isfinite(*value) ? *value : 0.0;
            ++k;
        }
    }

    void check_high_level_ranges(const FapFrame& frame, std::size_t line) const
    {
        auto check = [&](int value, int max, const char* field)
        {
            if (value < 0 || value > max)
            {
                fail(line, "expected " + std::string(field) + " in 0.." + std::to_string(max) + ", got " +
                               std::to_string(value));
            }
        };
        if (frame.mask.test(0))
        {
            const auto& v = frame.viseme;
            check(v.select1, 14, "viseme_select1");
            check(v.select2, 14, "viseme_select2");
            check(v.blend, 63, "viseme_blend");
            check(v.def, 1, "viseme_def");
        }
        if (frame.mask.test(1))
        {
            const auto& e = frame.expression;
            check(e.select1, 6, "expression_select1");
            check(e.intensity1, 63, "expression_intensity1");
            check(e.select2, 6, "expression_select2");
            check(e.intensity2, 63, "expression_intensity2");
            check(e.init_face, 1, "init_face");
            check(e.def, 1, "expression_def");
        }
    }

    std::string text_;
    std::string source_;
    FapReadOptions options_;
    std::vector<Line> lines_;
    std::vector<std::string> header_comments_;
    std::size_t pos_ = 0;
    std::size_t last_line_ = 1;
};

// Integral values as integers (what every player parses), "-0" for negative zero, anything else as the
// shortest decimal that reads back to the same double.
void append_number(std::string& out, double value)
{
    char buffer[32];
    std::to_chars_result written{};
    if (value == 0.0 && std::signbit(value))
    {
        out += "-0";
        return;
    }
    if (value == std::trunc(value) && std::abs(value) < 1e15)
    {
        written = std::to_chars(buffer, buffer + sizeof buffer, static_cast<long long>(value));
    }
    else
    {
        written = std::to_chars(buffer, buffer + sizeof buffer, value);
    }
    out.append(buffer, written.ptr);
}

bool is_single_token(std::string_view text)
{
    return !text.empty() && text.front() != '#' &&
           std::none_of(text.begin(), text.end(), [](char c) { return is_blank(c) || c == '\n'; });
}

void validate_for_writing(const FapSequence& sequence)
{
    if (!is_single_token(sequence.name))
    {
        throw Error("cannot write .fap: the sequence name " + in_quotes(sequence.name) +
                    " must be one non-empty token without blanks (it is a header field)");
    }
    if (!is_single_token(sequence.version) || !parse_double(sequence.version))
    {
        throw Error("cannot write .fap: version " + in_quotes(sequence.version) +
                    " is not a number such as 2.1");
    }
    if (!std::isfinite(sequence.frame_rate) || sequence.frame_rate <= 0)
    {
        throw Error("cannot write .fap: the frame rate must be positive, got " +
                    std::to_string(sequence.frame_rate));
    }
    for (const auto& comment : sequence.comments)
    {
        if (comment.find_first_of("\r\n") != std::string::npos)
        {
            throw Error("cannot write .fap: header comment " + in_quotes(comment) + " spans several lines");
        }
    }
    for (const FapFrame& frame : sequence.frames)
    {
        for (std::size_t i = 2; i < static_cast<std::size_t>(fap_count); ++i)
        {
            if (frame.mask.test(i) && !std::isfinite(frame.values[i]))
            {
                throw Error("cannot write .fap: " + fap_label(i) + " of frame " +
                            std::to_string(frame.frame_number) + " is not finite");
            }
        }
    }
}
} // namespace

FapReadResult read_fap_stream(std::istream& in, const std::string& source_name, const FapReadOptions& options)
{
    std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (in.bad())
    {
        throw Error("cannot read FAP file " + source_name);
    }
    return Parser(std::move(text), source_name, options).parse();
}

FapReadResult read_fap_file(const std::filesystem::path& path, const FapReadOptions& options)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        throw Error("cannot open FAP file " + path.string() + " (does it exist and is it readable?)");
    }
    return read_fap_stream(in, path.string(), options);
}

void write_fap_stream(std::ostream& out, const FapSequence& sequence)
{
    validate_for_writing(sequence);
    std::string text;
    for (const auto& comment : sequence.comments)
    {
        text += comment.empty() ? "#\n" : "# " + comment + "\n";
    }
    text += sequence.version + " " + sequence.name + " ";
    append_number(text, sequence.frame_rate);
    text += " " + std::to_string(sequence.frames.size()) + "\n";
    for (const FapFrame& frame : sequence.frames)
    {
        for (std::size_t i = 0; i < static_cast<std::size_t>(fap_count); ++i)
        {
            text += i == 0 ? "" : " ";
            text += frame.mask.test(i) ? '1' : '0';
        }
        text += "\n" + std::to_string(frame.frame_number);
        auto add_int = [&text](int value) { text += " " + std::to_string(value); };
        if (frame.mask.test(0))
        {
            const auto& v = frame.viseme;
            for (int field : {v.select1, v.select2, v.blend, v.def})
            {
                add_int(field);
            }
        }
        if (frame.mask.test(1))
        {
            const auto& e = frame.expression;
            for (int field : {e.select1, e.intensity1, e.select2, e.intensity2, e.init_face, e.def})
            {
                add_int(field);
            }
        }
        for (std::size_t i = 2; i < static_cast<std::size_t>(fap_count); ++i)
        {
            if (frame.mask.test(i))
            {
                text += ' ';
                append_number(text, frame.values[i]);
            }
        }
        text += '\n';
    }
    out << text;
}

void write_fap_file(const std::filesystem::path& path, const FapSequence& sequence)
{
    validate_for_writing(sequence); // before a temporary file exists
    write_file_atomically(path, [&sequence](std::ostream& out) { write_fap_stream(out, sequence); });
}

} // namespace facedrive::mpeg4
