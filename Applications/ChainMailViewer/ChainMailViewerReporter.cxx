#include "ChainMailViewerReporter.h"

#include <QInputDialog>
#include <QMessageBox>

#include <algorithm>
#include <iostream>

void ChainMailDialogReporter::Error(QWidget* parent, const QString& title, const QString& message)
{
  ++this->Errors;
  QMessageBox::critical(parent, title, message);
}

bool ChainMailDialogReporter::Ask(
  QWidget* parent, const QString& title, const QString& question, bool)
{
  return QMessageBox::question(parent, title, question, QMessageBox::Yes | QMessageBox::No,
           QMessageBox::No) == QMessageBox::Yes;
}

void ChainMailStderrReporter::Error(QWidget*, const QString& title, const QString& message)
{
  ++this->Errors;
  std::cerr << "ChainMailViewer: " << title.toStdString() << ": " << message.toStdString()
            << std::endl;
}

bool ChainMailStderrReporter::Ask(
  QWidget*, const QString& title, const QString& question, bool fallback)
{
  std::cerr << "ChainMailViewer: " << title.toStdString() << ": " << question.toStdString()
            << (fallback ? " (yes)" : " (no)") << std::endl;
  return fallback;
}

void ChainMailRecordingReporter::Error(QWidget*, const QString& title, const QString& message)
{
  ++this->Errors;
  this->Messages << title + ": " + message;
}

bool ChainMailRecordingReporter::Ask(QWidget*, const QString& title, const QString& question, bool)
{
  this->Questions << title + ": " + question;
  if (this->WhileAsking)
  {
    this->WhileAsking();
  }
  return this->Answer;
}

int ChainMailDialogReporter::Choose(QWidget* parent, const QString& title, const QString& question,
  const QStringList& choices, int fallback)
{
  bool ok = false;
  QString item = QInputDialog::getItem(parent, title, question, choices,
    std::max(0, std::min(fallback, static_cast<int>(choices.size()) - 1)), false, &ok);
  return ok ? static_cast<int>(choices.indexOf(item)) : -1;
}

int ChainMailStderrReporter::Choose(
  QWidget*, const QString& title, const QString& question, const QStringList& choices, int fallback)
{
  std::cerr << "ChainMailViewer: " << title.toStdString() << ": " << question.toStdString() << " ("
            << (fallback >= 0 && fallback < choices.size() ? choices[fallback].toStdString()
                                                           : "cancel")
            << ")" << std::endl;
  return fallback;
}

int ChainMailRecordingReporter::Choose(
  QWidget*, const QString& title, const QString& question, const QStringList&, int)
{
  this->Questions << title + ": " + question;
  return this->Choice;
}
