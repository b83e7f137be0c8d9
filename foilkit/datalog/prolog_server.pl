% foilkit's side of the SWI-Prolog bridge (foilkit/prolog.py starts it as a child process).
%
% Requests arrive on standard input, one Prolog term each:
%   load(File)                          consult File into module user
%   defined([Name/Arity, ...])          which of these predicates can be called
%   call(Name, Arity, InPositions, Seconds, MaxAnswers, Inputs)
%                                       Inputs is a list of lists of input terms
%   halt
% Every reply is one line of JSON on standard output. A load replies
% {"loaded": [Messages...]}, defined a list of 1 and 0; a call replies one line per input, then "end":
%   [[Out1, Out2, ...], ...]   the output tuples of every answer (possibly [])
%   {"over": "time"}           the call ran past Seconds
%   {"over": "answers"}        it had more than MaxAnswers answers
%   {"over": "nonground"}      an answer left an output unbound
%   {"error": Text}            it raised an exception
% A request that fails as a whole replies {"failed": Text} instead.
% Terms are JSON: numbers as numbers, atoms as strings, lists as arrays and a
% compound f(a,b) as {"f": ["a", "b"]}.

:- use_module(library(http/json)).
:- use_module(library(time)).

main :-
    set_stream(user_input, encoding(utf8)),
    set_stream(user_output, encoding(utf8)),
    prompt(_, ''),
    serve.

serve :-
    read_term(user_input, Request, []),
    (   Request == end_of_file
    ->  true
    ;   Request == halt
    ->  true
    ;   (   catch(handle(Request), E, (message_text(E, T), reply(json([failed=T]))))
        ->  true
        ;   reply(json([failed="the request failed"]))
        ),
        flush_output(user_output),
        serve
    ).

handle(load(File)) :-
    !,
    catch(load_quietly(File, Warnings), E, (message_text(E, T), Warnings = [T])),
    reply(json([loaded=Warnings])).
handle(call(Name, Arity, Ins, Seconds, Max, Inputs)) :-
    !,
    functor(Goal, Name, Arity),
    findall(P, (between(1, Arity, P), \+ memberchk(P, Ins)), Outs),
    forall(member(Values, Inputs), answer(Goal, Ins, Outs, Seconds, Max, Values)),
    reply(end).
handle(defined(Indicators)) :-
    !,
    maplist(defined_json, Indicators, Flags),
    reply(Flags).
handle(Other) :-
    message_text(unknown_request(Other), T),
    reply(json([error=T])).

% Is Name/Arity a predicate Prolog can call (loaded, built in, or in the autoload library)?
defined_json(Name/Arity, Flag) :-
    functor(Head, Name, Arity),
    (   ( predicate_property(user:Head, defined) ; '$in_library'(Name, Arity, _) )
    ->  Flag = 1
    ;   Flag = 0
    ).

% Warnings and errors printed while loading are collected, not shown.
:- dynamic collected/1.

load_quietly(File, Warnings) :-
    retractall(collected(_)),
    setup_call_cleanup(
        asserta((user:message_hook(Term, Kind, _) :- collect(Term, Kind)), Ref),
        load_files(user:File, [silent(true)]),
        erase(Ref)),
    findall(T, retract(collected(T)), Warnings).

collect(Term, Kind) :-
    memberchk(Kind, [error, warning]),
    message_text(Term, T),
    assertz(collected(T)).

message_text(Term, Text) :-
    (   catch(message_to_codes(Term, Codes), _, fail)
    ->  string_codes(Text, Codes)
    ;   format(string(Text), "~q", [Term])
    ).

message_to_codes(Term, Codes) :-
    '$messages':translate_message(Term, Lines, []),
    with_output_to(codes(Codes), print_message_lines(current_output, '', Lines)).

answer(Goal0, Ins, Outs, Seconds, Max, Values) :-
    copy_term(Goal0, Goal),
    bind(Ins, Values, Goal),
    maplist(goal_arg(Goal), Outs, OutVars),
    Limit is Max + 1,
    catch(call_with_time_limit(Seconds,
                               findnsols(Limit, OutVars, user:Goal, Found)),
          E, true),
    !,
    (   nonvar(E)
    ->  failure(E)
    ;   length(Found, N), N > Max
    ->  reply(json([over=answers]))
    ;   \+ ground(Found)
    ->  reply(json([over=nonground]))
    ;   maplist(maplist(to_json), Found, Json),
        reply(Json)
    ).
answer(_, _, _, _, _, _) :-
    reply([]).

failure(time_limit_exceeded) :- !, reply(json([over=time])).
failure(E) :- message_text(E, T), reply(json([error=T])).

goal_arg(Goal, P, V) :- arg(P, Goal, V).

bind([], [], _).
bind([P|Ps], [V|Vs], Goal) :- arg(P, Goal, V), bind(Ps, Vs, Goal).

to_json(T, T) :- number(T), !.
to_json([], []) :- !.
to_json(T, J) :- is_list(T), !, maplist(to_json, T, J).
to_json(T, T) :- atom(T), !.
to_json(T, T) :- string(T), !.
to_json(T, json([F=Js])) :- compound_name_arguments(T, F, As), maplist(to_json, As, Js).

reply(J) :- json_write(user_output, J, [width(0)]), nl(user_output).
